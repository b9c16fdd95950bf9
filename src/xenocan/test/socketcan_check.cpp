// SocketCAN check, run inside qemu on a stock Debian kernel with vcan0 (see
// vcan_qemu.sh): XenoInterface on socketcan://vcan0 against a scripted
// controller on a second raw socket, frames compared byte for byte.
// Prints one line per check and a last line "xenocan-socketcan: N passed, M failed".
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <optional>
#include <string>
#include <thread>

#include "xenocan/codec.hpp"
#include "xenocan/interface.hpp"
#include "xenocan/transport.hpp"

using namespace xenocan;

namespace {

int passed = 0, failed = 0;

void check(bool ok, const std::string& name, const std::string& detail = "") {
  if (ok) {
    ++passed;
    std::printf("ok - %s\n", name.c_str());
  } else {
    ++failed;
    std::printf("FAIL - %s: %s\n", name.c_str(), detail.c_str());
  }
  std::fflush(stdout);
}

void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

// The first frame with `id` within `timeout` s (others are skipped).
std::optional<Frame> expect(Transport& peer, uint32_t id, double timeout = 1.0) {
  double end = XenoInterface::now() + timeout;
  while (XenoInterface::now() < end) {
    Received r = peer.receive(0.01);
    if (r.status == Received::Status::frame && r.frame.id == id && !r.frame.extended) return r.frame;
  }
  return std::nullopt;
}

void check_frame(const std::optional<Frame>& got, const std::string& want, const std::string& name) {
  std::string text = got ? got->str() : std::string("nothing");
  check(text == want, name, "expected " + want + ", got " + text);
}

bool wait_until(const std::function<bool()>& pred, double timeout) {
  double end = XenoInterface::now() + timeout;
  while (XenoInterface::now() < end) {
    if (pred()) return true;
    sleep_s(0.005);
  }
  return pred();
}

// One 0x084 joystick frame from the controller; the 0x081 sent in answer.
std::optional<Frame> joystick(Transport& peer, const Codec& codec, int angular, int linear) {
  peer.send(codec.joystick(0x084, angular, linear));
  return expect(peer, 0x081, 0.5);
}

}  // namespace

int main(int argc, char** argv) {
  std::string iface = argc > 1 ? argv[1] : "vcan0";
  std::string url = "socketcan://" + iface;
  Profile profile;
  profile.reconnect_period = 0.05;
  profile.bus_silence_timeout = 0.3;
  profile.command_timeout = 0.5;  // margin for a slow emulated CPU; staleness is checked after 0.6 s
  Codec codec(profile);
  try {
    auto peer = open_transport(url);  // the scripted controller
    auto nav = std::shared_ptr<Transport>(open_transport(url));
    XenoInterface chair(nav, profile);
    chair.start();

    check_frame(expect(*peer, 0x672), "672#0701000000000000", "keep-alive on the bus");

    peer->send(codec.joystick(0x081, 0, 0));
    check_frame(expect(*peer, 0x702), "702#2B00300284000000", "joystick redirected to 0x084 by SDO");

    check_frame(joystick(*peer, codec, 20, 40), "081#0000006400030000", "starts stopped: zero motion");
    chair.set_stop(false);
    const uint8_t user[8] = {0x14, 0x28, 0x00, 0x64, 0x00, 0x03, 0xAA, 0x55};
    peer->send(Frame(0x084, user, 8));
    check_frame(expect(*peer, 0x081, 0.5), "081#142800640003AA55", "user mode: the joystick payload unchanged");

    // Mode toggle: gear 2 reported, one horn press -> autonomous, the command is injected.
    peer->send(codec.gear_report(2));
    peer->send(codec.horn(true));
    check(wait_until([&] { return chair.status().autonomous_mode_enabled; }, 1.0), "horn press: autonomous mode");
    sleep_s(0.1);  // gear settle
    chair.set_command(0.2, 0.5);
    check_frame(joystick(*peer, codec, -30, -30), "081#1432006400030000", "autonomous: the command injected");
    sleep_s(0.6);
    check_frame(joystick(*peer, codec, 0, 0), "081#0000006400030000", "stale command: zero motion");

    chair.set_command(0.2, 0.5);
    chair.set_stop(true);
    check_frame(joystick(*peer, codec, 0, 0), "081#0000006400030000", "stop input: zero motion");
    chair.set_stop(false);
    chair.set_command(0.2, 0.5);
    check_frame(joystick(*peer, codec, 0, 0), "081#1432006400030000", "stop released: motion again");

    // Bus down and recovery, without restarting anything.
    uint32_t reconnects = chair.status().reconnects;
    check(std::system(("ip link set " + iface + " down").c_str()) == 0, "ip link set down");
    check(wait_until([&] { return !chair.status().can_connected; }, 2.0), "bus down: can_connected false");
    check(wait_until([&] { return chair.status().can_transfer_error; }, 2.0), "bus down: can_transfer_error");
    sleep_s(0.2);
    check(std::system(("ip link set " + iface + " up").c_str()) == 0, "ip link set up");
    peer->reopen();
    check_frame(expect(*peer, 0x672, 2.0), "672#0701000000000000", "bus up: keep-alive again");
    peer->send(codec.gear_report(2));
    check(wait_until([&] { return chair.status().can_connected && !chair.status().can_transfer_error; }, 2.0),
          "bus up: can_connected, no transfer error");
    check(chair.status().reconnects > reconnects, "bus up: reconnected");
    chair.set_command(0.2, 0.5);
    check_frame(joystick(*peer, codec, 0, 0), "081#1432006400030000", "bus up: driving again");

    peer->send(codec.horn(true));
    check(wait_until([&] { return !chair.status().autonomous_mode_enabled; }, 1.0), "horn press: user mode");
    chair.stop();
    check_frame(expect(*peer, 0x702), "702#2B00300281000000", "shutdown: joystick back to 0x081");
  } catch (const std::exception& e) {
    check(false, "no exception", e.what());
  }
  std::printf("xenocan-socketcan: %d passed, %d failed\n", passed, failed);
  std::fflush(stdout);
  return failed == 0 ? 0 : 1;
}
