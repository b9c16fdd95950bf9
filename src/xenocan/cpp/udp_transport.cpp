// udp://HOST:PORT[?peer=HOST:PORT][&allow_remote=1]: one datagram per frame,
// each the 16-byte struct can_frame.  HOST:PORT is the local address to bind
// (port 0: any free port, see url()); frames go to `peer`, or, without one,
// to whoever sent the last well-formed frame.  With a peer, datagrams from
// anyone else are rejected.  Loopback addresses only unless allow_remote=1:
// a wheelchair's bus must not be reachable from the network by accident.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <cstring>
#include <stdexcept>

#include "fd_transport.hpp"

namespace xenocan {
namespace {

sockaddr_in make_addr(const std::string& host, int port, bool allow_remote, const std::string& url) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  std::string h = host == "localhost" ? "127.0.0.1" : host;
  if (inet_pton(AF_INET, h.c_str(), &a.sin_addr) != 1) {
    throw std::invalid_argument("udp transport needs a numeric IPv4 address, got '" + host +
                                "' in '" + url + "'");
  }
  if (!allow_remote && (ntohl(a.sin_addr.s_addr) >> 24) != 127) {
    throw std::invalid_argument("udp transport is loopback-only (127.0.0.0/8) unless the URL "
                                "says allow_remote=1: '" + url + "'");
  }
  if (port < 0 || port > 65535) throw std::invalid_argument("udp transport needs a port: '" + url + "'");
  a.sin_port = htons(static_cast<uint16_t>(port));
  return a;
}

std::string addr_str(const sockaddr_in& a) {
  char buf[INET_ADDRSTRLEN] = {0};
  inet_ntop(AF_INET, &a.sin_addr, buf, sizeof buf);
  return std::string(buf) + ":" + std::to_string(ntohs(a.sin_port));
}

class UdpTransport : public FdTransport {
 public:
  explicit UdpTransport(const Url& url) : FdTransport("udp") {
    auto flag = url.query.find("allow_remote");
    bool allow_remote = flag != url.query.end() && flag->second == "1";
    for (auto& kv : url.query) {
      if (kv.first != "peer" && kv.first != "allow_remote") {
        throw std::invalid_argument("udp transport: unknown option '" + kv.first + "' in '" +
                                    url.text + "' (known: peer, allow_remote)");
      }
    }
    if (url.port < 0) throw std::invalid_argument("udp transport needs HOST:PORT: '" + url.text + "'");
    local_ = make_addr(url.host, url.port, allow_remote, url.text);
    auto peer = url.query.find("peer");
    if (peer != url.query.end()) {
      Url p = parse_url("udp://" + peer->second);
      if (p.port <= 0) throw std::invalid_argument("udp peer needs HOST:PORT: '" + url.text + "'");
      peer_ = make_addr(p.host, p.port, allow_remote, url.text);
      has_peer_ = fixed_peer_ = true;
    }
    allow_remote_ = allow_remote;
    reopen();
  }
  bool reopen() override {
    close();
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) return fail("socket: ");
    // A 16-byte datagram costs ~1 KiB of buffer: the default holds only ~200 frames.
    int rcvbuf = 1 << 20;  // the kernel caps it at net.core.rmem_max
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&local_), sizeof local_) != 0) {
      return fail_close("bind " + addr_str(local_) + ": ");
    }
    // Keep the port the kernel chose, so a reopen binds the same one.
    socklen_t len = sizeof local_;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&local_), &len);
    return true;
  }

  bool send(const Frame& frame) override {
    if (!check_open()) return false;
    if (!has_peer_) return fail_msg("udp transport has no peer yet (none configured, none heard)");
    Wire w = to_wire(frame);
    ssize_t n = ::sendto(fd_, w.data(), w.size(), 0, reinterpret_cast<const sockaddr*>(&peer_),
                         sizeof peer_);
    if (n != static_cast<ssize_t>(w.size())) return fail("sendto " + addr_str(peer_) + ": ");
    return true;
  }

  Received receive(double timeout_s) override {
    Received r;
    if (!wait_readable(timeout_s, r)) return r;
    uint8_t buf[64];
    sockaddr_in from{};
    socklen_t flen = sizeof from;
    // MSG_TRUNC: the real length of an oversized datagram, so it is rejected, not cut to fit.
    ssize_t n = ::recvfrom(fd_, buf, sizeof buf, MSG_DONTWAIT | MSG_TRUNC,
                           reinterpret_cast<sockaddr*>(&from), &flen);
    if (n < 0) return read_failed("recvfrom: ");
    if (fixed_peer_ && (from.sin_addr.s_addr != peer_.sin_addr.s_addr || from.sin_port != peer_.sin_port)) {
      r.status = Received::Status::rejected;
      r.error = "datagram from " + addr_str(from) + ", not the peer " + addr_str(peer_);
      return r;
    }
    if (!allow_remote_ && (ntohl(from.sin_addr.s_addr) >> 24) != 127) {
      r.status = Received::Status::rejected;
      r.error = "datagram from non-loopback " + addr_str(from);
      return r;
    }
    auto frame = from_wire(buf, static_cast<std::size_t>(n) > sizeof buf ? sizeof buf + 1 : static_cast<std::size_t>(n));
    if (!frame) {
      r.status = Received::Status::malformed;
      r.error = "datagram of " + std::to_string(n) + " bytes is no struct can_frame";
      return r;
    }
    if (!fixed_peer_) {
      peer_ = from;
      has_peer_ = true;
    }
    r.status = Received::Status::frame;
    r.frame = *frame;
    return r;
  }

  std::string url() const override {
    std::string u = "udp://" + addr_str(local_);
    std::string q;
    if (fixed_peer_) q += "peer=" + addr_str(peer_);
    if (allow_remote_) q += std::string(q.empty() ? "" : "&") + "allow_remote=1";
    return q.empty() ? u : u + "?" + q;
  }

 private:
  bool fail_msg(const std::string& what) {
    last_error_ = what;
    return false;
  }

  sockaddr_in local_{};
  sockaddr_in peer_{};
  bool has_peer_ = false;
  bool fixed_peer_ = false;
  bool allow_remote_ = false;
};

}  // namespace

void register_udp_transport() {
  register_transport("udp", [](const Url& url) { return std::make_unique<UdpTransport>(url); });
}

}  // namespace xenocan
