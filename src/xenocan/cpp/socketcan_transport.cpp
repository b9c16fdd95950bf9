// socketcan://IFACE: a raw CAN socket (CAN_RAW) bound to one interface
// (can0 on the chair, vcan0 in the qemu test).  A bus that goes down
// (ENETDOWN, ENODEV) reports an error; reopen() succeeds again once the
// interface exists and is up.
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "xenocan/transport.hpp"

namespace xenocan {
namespace {

class SocketCanTransport : public Transport {
 public:
  explicit SocketCanTransport(const Url& url) : iface_(url.host) {
    if (iface_.empty() || iface_.size() >= IFNAMSIZ || url.port >= 0 || !url.query.empty()) {
      throw std::invalid_argument("socketcan transport URL is socketcan://IFACE, e.g. "
                                  "socketcan://can0: '" + url.text + "'");
    }
    reopen();
  }
  ~SocketCanTransport() override { close(); }

  bool reopen() override {
    close();
    fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
    if (fd_ < 0) return fail("socket(PF_CAN) (does this kernel have CAN?): ");
    ifreq ifr{};
    std::strncpy(ifr.ifr_name, iface_.c_str(), IFNAMSIZ - 1);
    if (::ioctl(fd_, SIOCGIFINDEX, &ifr) != 0) return fail_close("interface " + iface_ + ": ");
    int index = ifr.ifr_ifindex;
    if (::ioctl(fd_, SIOCGIFFLAGS, &ifr) != 0) return fail_close("interface " + iface_ + ": ");
    if (!(ifr.ifr_flags & IFF_UP)) {
      close();
      last_error_ = "interface " + iface_ + " is down";
      return false;
    }
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = index;
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      return fail_close("bind " + iface_ + ": ");
    }
    return true;
  }

  bool is_open() const override { return fd_ >= 0; }
  void close() override {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

  bool send(const Frame& frame) override {
    if (fd_ < 0) {
      last_error_ = "socketcan transport is closed";
      return false;
    }
    Wire w = to_wire(frame);
    ssize_t n = ::write(fd_, w.data(), w.size());
    if (n != static_cast<ssize_t>(w.size())) return fail("write " + iface_ + ": ");
    return true;
  }

  Received receive(double timeout_s) override {
    Received r;
    if (fd_ < 0) {
      r.status = Received::Status::error;
      r.error = "socketcan transport is closed";
      return r;
    }
    pollfd p{fd_, POLLIN, 0};
    int ms = timeout_s <= 0 ? 0 : static_cast<int>(std::ceil(timeout_s * 1000.0));
    int ready = ::poll(&p, 1, ms);
    if (ready == 0) return r;
    if (ready < 0 && errno == EINTR) return r;
    uint8_t buf[sizeof(can_frame)];
    ssize_t n = ready < 0 ? -1 : ::recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
    if (n < 0) {
      if (ready > 0 && (errno == EAGAIN || errno == EINTR)) return r;
      r.status = Received::Status::error;
      r.error = "read " + iface_ + ": " + std::strerror(errno);
      last_error_ = r.error;
      return r;
    }
    auto frame = from_wire(buf, static_cast<std::size_t>(n));
    if (!frame) {
      r.status = Received::Status::malformed;
      r.error = "read of " + std::to_string(n) + " bytes is no struct can_frame";
      return r;
    }
    r.status = Received::Status::frame;
    r.frame = *frame;
    return r;
  }

  std::string url() const override { return "socketcan://" + iface_; }

 private:
  bool fail(const std::string& what) {
    last_error_ = what + std::strerror(errno);
    return false;
  }
  bool fail_close(const std::string& what) {
    fail(what);
    close();
    return false;
  }

  std::string iface_;
  int fd_ = -1;
};

}  // namespace

void register_socketcan_transport() {
  register_transport("socketcan",
                     [](const Url& url) { return std::make_unique<SocketCanTransport>(url); });
}

}  // namespace xenocan
