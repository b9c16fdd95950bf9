// What the socket-based transports (udp, socketcan) share: the descriptor,
// waiting for it, and errno-based errors.  Private to the library.
#pragma once

#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <string>

#include "xenocan/transport.hpp"

namespace xenocan {

class FdTransport : public Transport {
 public:
  ~FdTransport() override { FdTransport::close(); }
  bool is_open() const override { return fd_ >= 0; }
  void close() override {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 protected:
  explicit FdTransport(std::string name) : name_(std::move(name)) {}

  // True when the socket is readable; else `r` says timeout or error (closed, poll failed).
  bool wait_readable(double timeout_s, Received& r) {
    if (fd_ < 0) {
      r.status = Received::Status::error;
      r.error = name_ + " transport is closed";
      return false;
    }
    pollfd p{fd_, POLLIN, 0};
    int ms = timeout_s <= 0 ? 0 : static_cast<int>(std::ceil(timeout_s * 1000.0));
    int ready = ::poll(&p, 1, ms);
    if (ready > 0) return true;
    if (ready < 0 && errno != EINTR) {
      r.status = Received::Status::error;
      r.error = std::string("poll: ") + std::strerror(errno);
    }
    return false;  // timeout (or a signal: the caller simply calls again)
  }

  // A failed read: nothing (try again) or an error.
  Received read_failed(const std::string& what) {
    Received r;
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return r;
    r.status = Received::Status::error;
    r.error = what + std::strerror(errno);
    last_error_ = r.error;
    return r;
  }

  bool check_open() {
    if (fd_ >= 0) return true;
    last_error_ = name_ + " transport is closed";
    return false;
  }

  bool fail(const std::string& what) {
    last_error_ = what + std::strerror(errno);
    return false;
  }

  bool fail_close(const std::string& what) {
    fail(what);
    close();
    return false;
  }

  int fd_ = -1;
  std::string name_;
};

}  // namespace xenocan
