// socketcan://IFACE: a raw CAN socket (CAN_RAW) bound to one interface
// (can0 on the chair, vcan0 in the qemu test).  A bus that goes down
// (ENETDOWN, ENODEV) reports an error; reopen() succeeds again once the
// interface exists and is up.
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>

#include <cstring>
#include <stdexcept>

#include "fd_transport.hpp"

namespace xenocan {
namespace {

class SocketCanTransport : public FdTransport {
 public:
  explicit SocketCanTransport(const Url& url) : FdTransport("socketcan"), iface_(url.host) {
    if (iface_.empty() || iface_.size() >= IFNAMSIZ || url.port >= 0 || !url.query.empty()) {
      throw std::invalid_argument("socketcan transport URL is socketcan://IFACE, e.g. "
                                  "socketcan://can0: '" + url.text + "'");
    }
    reopen();
  }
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
    // Bus-off and controller trouble arrive as error frames (reported as transfer errors).
    can_err_mask_t errors = CAN_ERR_BUSOFF | CAN_ERR_CRTL | CAN_ERR_RESTARTED;
    ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &errors, sizeof errors);
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = index;
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      return fail_close("bind " + iface_ + ": ");
    }
    return true;
  }

  bool send(const Frame& frame) override {
    if (!check_open()) return false;
    Wire w = to_wire(frame);
    ssize_t n = ::write(fd_, w.data(), w.size());
    if (n != static_cast<ssize_t>(w.size())) return fail("write " + iface_ + ": ");
    return true;
  }

  Received receive(double timeout_s) override {
    Received r;
    if (!wait_readable(timeout_s, r)) return r;
    uint8_t buf[sizeof(can_frame)];
    ssize_t n = ::recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
    if (n < 0) return read_failed("read " + iface_ + ": ");  // ENETDOWN: the bus went down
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
  std::string iface_;
};

}  // namespace

void register_socketcan_transport() {
  register_transport("socketcan",
                     [](const Url& url) { return std::make_unique<SocketCanTransport>(url); });
}

}  // namespace xenocan
