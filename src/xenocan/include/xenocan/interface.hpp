// XenoInterface: runs XenoProtocol on a transport in its own I/O thread.
// Callbacks run on a second thread, so a slow or hung callback (a Python
// one waiting for the GIL, say) never delays the joystick frames or the
// command watchdog.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <variant>

#include "xenocan/protocol.hpp"
#include "xenocan/transport.hpp"

namespace xenocan {

class XenoInterface {
 public:
  using StatusCallback = std::function<void(const Status&)>;
  using EventCallback = std::function<void(const Event&)>;

  XenoInterface(std::shared_ptr<Transport> transport, Profile profile = Profile());
  ~XenoInterface();  // stop()
  XenoInterface(const XenoInterface&) = delete;
  XenoInterface& operator=(const XenoInterface&) = delete;

  void start();
  // Sets the stop input and waits (up to 0.2 s) until the power module got a
  // zero-motion frame, then ends the loop and hands the chair back to its
  // joystick (shutdown_frames).  The stop input stays set for a later start().
  void stop();
  bool running() const { return running_; }

  // [-1, 1], + = left / forward; obeyed only in autonomous mode and while fresh.
  void set_command(double angular, double linear);
  void set_stop(bool stop);
  Status status() const;
  // Set before start(); one of each.
  void on_status(StatusCallback cb);
  void on_event(EventCallback cb);
  // Callbacks that threw (their exceptions are swallowed so the loop goes on) and
  // items dropped because the callback thread lagged behind.
  uint64_t callback_errors() const { return callback_errors_; }
  uint64_t callbacks_dropped() const { return callbacks_dropped_; }
  static double now();  // the monotonic clock [s]: the protocol's clock unless set_time() was called
  // Simulated time (a simulator's /clock under /use_sim_time): from the first call on, the
  // protocol's clock is the last `t` [s] given here, so its timeouts and keep-alives follow it
  // (a paused clock times nothing out).
  void set_time(double t);
  double time() const;  // the protocol's clock now [s]

 private:
  void loop();
  void dispatch_loop();
  void send_all(const std::vector<Frame>& frames, double now);
  void queue_events();

  std::shared_ptr<Transport> transport_;
  XenoProtocol protocol_;
  mutable std::mutex mutex_;  // guards protocol_ and transport_ use
  std::atomic<bool> running_{false};
  std::atomic<bool> external_clock_{false};
  std::atomic<double> external_time_{0.0};
  std::thread io_thread_;
  std::thread dispatch_thread_;

  // One queued callback: a status snapshot or an event.
  using Item = std::variant<Status, Event>;
  std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::deque<Item> queue_;
  bool dispatch_stop_ = false;
  StatusCallback status_cb_;
  EventCallback event_cb_;
  std::atomic<uint64_t> callback_errors_{0};
  std::atomic<uint64_t> callbacks_dropped_{0};
};

}  // namespace xenocan
