// memory://NAME: an in-process bus.  Every transport opened on the same
// name sees the frames the others send (like CAN, not its own), so tests
// can put the protocol engine and a scripted controller on one bus.
// set_memory_bus_down() simulates losing the bus.  A reader that falls
// kQueueLimit frames behind loses the newest ones, as a full CAN receive
// FIFO does, and counts them (frames_dropped()).
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "xenocan/memory_transport.hpp"

namespace xenocan {
namespace {

struct Endpoint;

struct Bus {
  std::mutex mutex;
  std::vector<Endpoint*> endpoints;
  bool down = false;
};

struct Endpoint {
  std::deque<Frame> queue;
  std::condition_variable cv;
  bool saw_down = false;  // reports the loss once per endpoint, as a socket error would
  uint64_t dropped = 0;   // frames lost to a full queue
};

std::mutex& buses_mutex() {
  static std::mutex m;
  return m;
}
// Buses live as long as the process: a test may take one down before anyone opens it.
std::map<std::string, std::shared_ptr<Bus>>& buses() {
  static std::map<std::string, std::shared_ptr<Bus>> b;
  return b;
}

std::shared_ptr<Bus> bus_named(const std::string& name) {
  std::lock_guard<std::mutex> lock(buses_mutex());
  auto& bus = buses()[name];
  if (!bus) bus = std::make_shared<Bus>();
  return bus;
}

constexpr std::size_t kQueueLimit = 4096;  // a stalled reader drops, never grows without bound

class MemoryTransport : public Transport {
 public:
  explicit MemoryTransport(const Url& url) : name_(url.host) {
    if (name_.empty() || url.port >= 0 || !url.query.empty()) {
      throw std::invalid_argument("memory transport URL is memory://NAME: '" + url.text + "'");
    }
    bus_ = bus_named(name_);
    reopen();
  }
  ~MemoryTransport() override { close(); }

  bool reopen() override {
    close();
    std::lock_guard<std::mutex> lock(bus_->mutex);
    if (bus_->down) {
      last_error_ = "memory bus " + name_ + " is down";
      return false;
    }
    self_.queue.clear();
    self_.saw_down = false;
    bus_->endpoints.push_back(&self_);
    open_ = true;
    return true;
  }

  bool is_open() const override { return open_; }
  void close() override {
    std::lock_guard<std::mutex> lock(bus_->mutex);
    auto& eps = bus_->endpoints;
    for (auto it = eps.begin(); it != eps.end(); ++it) {
      if (*it == &self_) {
        eps.erase(it);
        break;
      }
    }
    open_ = false;
    self_.cv.notify_all();
  }

  bool send(const Frame& frame) override {
    std::lock_guard<std::mutex> lock(bus_->mutex);
    if (!open_) {
      last_error_ = "memory transport is closed";
      return false;
    }
    if (bus_->down) {
      last_error_ = "memory bus " + name_ + " is down";
      return false;
    }
    for (Endpoint* ep : bus_->endpoints) {
      if (ep == &self_) continue;
      if (ep->queue.size() < kQueueLimit) {
        ep->queue.push_back(frame);
      } else {
        ++ep->dropped;
      }
      ep->cv.notify_all();
    }
    return true;
  }

  Received receive(double timeout_s) override {
    Received r;
    std::unique_lock<std::mutex> lock(bus_->mutex);
    auto ready = [&] { return !open_ || bus_->down || !self_.queue.empty(); };
    if (timeout_s > 0) {
      self_.cv.wait_for(lock, std::chrono::duration<double>(timeout_s), ready);
    }
    if (!open_ || (bus_->down && !self_.saw_down)) {
      if (open_) self_.saw_down = true;
      r.status = Received::Status::error;
      r.error = open_ ? "memory bus " + name_ + " is down" : "memory transport is closed";
      return r;
    }
    if (self_.queue.empty()) return r;
    r.status = Received::Status::frame;
    r.frame = self_.queue.front();
    self_.queue.pop_front();
    return r;
  }

  std::string url() const override { return "memory://" + name_; }

  uint64_t frames_dropped() const override {
    std::lock_guard<std::mutex> lock(bus_->mutex);
    return self_.dropped;
  }


 private:
  std::string name_;
  std::shared_ptr<Bus> bus_;
  Endpoint self_;
  bool open_ = false;
};

}  // namespace

void set_memory_bus_down(const std::string& name, bool down) {
  auto bus = bus_named(name);
  std::lock_guard<std::mutex> lock(bus->mutex);
  bus->down = down;
  for (Endpoint* ep : bus->endpoints) {
    if (!down) ep->saw_down = false;
    ep->cv.notify_all();
  }
}

void register_memory_transport() {
  register_transport("memory", [](const Url& url) { return std::make_unique<MemoryTransport>(url); });
}

}  // namespace xenocan
