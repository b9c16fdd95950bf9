// Frame transports: an abstract base, one module per transport, chosen by
// the scheme of a URL ("socketcan://can0", "udp://127.0.0.1:47000?peer=...",
// "memory://name").
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "xenocan/frame.hpp"

namespace xenocan {

// A parsed transport URL: scheme://host[:port][?key=value&...].
struct Url {
  std::string scheme;
  std::string host;
  int port = -1;  // -1: none given
  std::map<std::string, std::string> query;
  std::string text;
};
// Throws std::invalid_argument with the reason for a malformed URL.
Url parse_url(const std::string& text);

struct Received {
  enum class Status {
    frame,      // `frame` holds a well-formed frame
    timeout,    // nothing arrived in time
    malformed,  // something arrived that is no CAN frame (wrong size, dlc > 8, ...)
    rejected,   // a datagram from a sender that is not the configured peer
    error,      // the transport failed (bus down, socket closed): reopen it
  };
  Status status = Status::timeout;
  Frame frame;
  std::string error;  // for error, malformed and rejected
};

class Transport {
 public:
  virtual ~Transport() = default;
  // Sends one frame; false (with last_error()) where the transport failed.
  virtual bool send(const Frame& frame) = 0;
  // Waits up to timeout_s for one frame.
  virtual Received receive(double timeout_s) = 0;
  // Closes and opens the underlying socket again; false while that fails.
  virtual bool reopen() = 0;
  virtual bool is_open() const = 0;
  virtual void close() = 0;
  // The URL with what opening resolved (e.g. the port a udp://...:0 got).
  virtual std::string url() const = 0;
  std::string last_error() const { return last_error_; }
  // Frames meant for this reader that were lost before it read them (its
  // receive queue was full) since it was created; 0 where the transport
  // cannot tell (udp://, socketcan://: the kernel drops unseen).
  virtual uint64_t frames_dropped() const { return 0; }

 protected:
  std::string last_error_;
};

using TransportFactory = std::function<std::unique_ptr<Transport>(const Url&)>;

// Registers a factory for a scheme; transports register themselves at start-up.
void register_transport(const std::string& scheme, TransportFactory factory);
std::vector<std::string> transport_schemes();
// Opens the transport the URL names.  Throws std::invalid_argument for an
// unknown scheme or a bad URL; where opening fails, throws std::runtime_error
// if require_open, else returns the transport closed (reopen() retries).
std::unique_ptr<Transport> open_transport(const std::string& url, bool require_open = true);

// Forces the transport modules into a static link (their registrations).
void register_builtin_transports();

}  // namespace xenocan
