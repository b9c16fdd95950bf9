// A copied or moved XenoProtocol keeps working on its own profile after the
// original is gone and another protocol took its storage.  Run by
// test_protocol.py; exit status 0 = pass, 1 = a check failed (printed).
//
// The original is built in a std::optional, copied and moved from, reset and
// re-emplaced with another profile in the same storage: a protocol that
// refers to the original's profile (a reference member) would now answer
// with the second profile's joystick id.
#include <cstdio>
#include <optional>
#include <utility>

#include "xenocan/protocol.hpp"

using xenocan::Profile;
using xenocan::XenoProtocol;

namespace {

int failures = 0;

void expect_hand_back_to(const char* what, const XenoProtocol& protocol, uint32_t id) {
  const auto frames = protocol.shutdown_frames();
  const uint32_t got = frames.size() == 1 ? frames[0].data[4] : 0xFFFFFFFFu;
  if (got != id) {
    std::printf("%s: hands the joystick back to 0x%03X, expected 0x%03X\n", what, got, id);
    ++failures;
  }
}

}  // namespace

int main() {
  Profile first;
  first.joystick_active_id = 0x081;
  Profile second;
  second.joystick_active_id = 0x083;

  std::optional<XenoProtocol> storage(std::in_place, first);
  XenoProtocol copied(*storage);
  XenoProtocol assigned{second};
  assigned = *storage;
  XenoProtocol moved(std::move(*storage));
  storage.reset();
  storage.emplace(second);  // same storage, another profile
  expect_hand_back_to("copy", copied, 0x081);
  expect_hand_back_to("copy-assigned", assigned, 0x081);
  expect_hand_back_to("moved-to", moved, 0x081);
  expect_hand_back_to("new protocol in the old storage", *storage, 0x083);
  if (failures == 0) std::printf("ok\n");
  return failures == 0 ? 0 : 1;
}
