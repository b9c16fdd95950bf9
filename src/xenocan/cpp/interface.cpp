#include "xenocan/interface.hpp"

#include <chrono>
#include <optional>
#include <stdexcept>

namespace xenocan {

namespace {
constexpr double kLoopPeriod = 0.005;   // longest wait in receive: timers run at >= 200 Hz
constexpr std::size_t kQueueLimit = 256;
}  // namespace

double XenoInterface::now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void XenoInterface::set_time(double t) {
  external_time_ = t;
  external_clock_ = true;
}

double XenoInterface::time() const { return external_clock_ ? external_time_.load() : now(); }

XenoInterface::XenoInterface(std::shared_ptr<Transport> transport, Profile profile)
    : transport_(std::move(transport)), protocol_(std::move(profile)) {
  if (!transport_) throw std::invalid_argument("XenoInterface needs a transport");
}

XenoInterface::~XenoInterface() { stop(); }

void XenoInterface::on_status(StatusCallback cb) {
  std::lock_guard<std::mutex> lock(queue_mutex_);
  status_cb_ = std::move(cb);
}

void XenoInterface::on_event(EventCallback cb) {
  std::lock_guard<std::mutex> lock(queue_mutex_);
  event_cb_ = std::move(cb);
}

void XenoInterface::start() {
  if (running_.exchange(true)) return;
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    dispatch_stop_ = false;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    protocol_.on_transport_open(transport_->is_open(), time());
  }
  dispatch_thread_ = std::thread(&XenoInterface::dispatch_loop, this);
  io_thread_ = std::thread(&XenoInterface::loop, this);
}

void XenoInterface::stop() {
  if (!running_) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    protocol_.set_stop(true);
  }
  // The last motion frame the power module hears from us must be zero: wait
  // for the next 0x084 to be answered (the joystick's cadence is ~10-20 ms).
  // Wall time on purpose: shutting down must end even while a simulated clock stands still.
  const double give_up = now() + 0.2;
  while (now() < give_up) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (protocol_.last_motion_zero() || !transport_->is_open()) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (!running_.exchange(false)) return;
  if (io_thread_.joinable()) io_thread_.join();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (transport_->is_open()) send_all(protocol_.shutdown_frames(), time());
    queue_events();
  }
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    dispatch_stop_ = true;
  }
  queue_cv_.notify_all();
  if (dispatch_thread_.joinable()) {
    // A callback that drops the last reference to its interface ends up here.
    if (dispatch_thread_.get_id() == std::this_thread::get_id()) dispatch_thread_.detach();
    else dispatch_thread_.join();
  }
}

void XenoInterface::set_command(double angular, double linear) {
  std::lock_guard<std::mutex> lock(mutex_);
  protocol_.set_command(angular, linear, time());
}

void XenoInterface::set_stop(bool stop) {
  std::lock_guard<std::mutex> lock(mutex_);
  protocol_.set_stop(stop);
}

Status XenoInterface::status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return protocol_.status(time());
}

void XenoInterface::send_all(const std::vector<Frame>& frames, double t) {
  for (const Frame& f : frames) {
    bool ok = transport_->send(f);
    protocol_.on_sent(ok, ok ? "" : transport_->last_error(), t);
    if (!ok) {
      transport_->close();  // reopened by the loop after reconnect_period
      protocol_.on_transport_open(false, t);
      break;
    }
  }
}

void XenoInterface::queue_events() {
  auto events = protocol_.take_events();
  if (events.empty()) return;
  std::lock_guard<std::mutex> lock(queue_mutex_);
  for (auto& e : events) {
    if (queue_.size() >= kQueueLimit) {
      queue_.pop_front();
      ++callbacks_dropped_;
    }
    queue_.push_back(Item{std::move(e)});
  }
  queue_cv_.notify_all();
}

void XenoInterface::loop() {
  const Profile& p = protocol_.codec().profile();
  double next_status = time();
  double next_reopen = time();
  while (running_) {
    double t = time();
    bool open;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      open = transport_->is_open();
      if (!open && t >= next_reopen) {
        open = transport_->reopen();
        next_reopen = t + p.reconnect_period;
        protocol_.on_transport_open(open, t);
        if (!open) protocol_.on_receive_error(transport_->last_error(), t);
      }
    }
    Received r;
    if (open) {
      // Only this thread receives, so the lock is not held while waiting.
      r = transport_->receive(kLoopPeriod);
    } else {
      std::this_thread::sleep_for(std::chrono::duration<double>(kLoopPeriod));
      r.status = Received::Status::timeout;
    }
    t = time();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      switch (r.status) {
        case Received::Status::frame:
          send_all(protocol_.on_frame(r.frame, t), t);
          break;
        case Received::Status::malformed:
        case Received::Status::rejected:
          protocol_.on_garbage(t);
          break;
        case Received::Status::error:
          protocol_.on_receive_error(r.error, t);
          transport_->close();
          protocol_.on_transport_open(false, t);
          next_reopen = t + p.reconnect_period;
          break;
        case Received::Status::timeout:
          break;
      }
      if (transport_->is_open()) send_all(protocol_.on_tick(t), t);
      else protocol_.on_tick(t);
      queue_events();
      if (t >= next_status) {
        next_status = t + p.status_period;
        std::lock_guard<std::mutex> qlock(queue_mutex_);
        if (status_cb_) {
          // A lagging status consumer only needs the newest snapshot.
          if (queue_.size() >= kQueueLimit) {
            queue_.pop_front();
            ++callbacks_dropped_;
          }
          queue_.push_back(Item{protocol_.status(t)});
          queue_cv_.notify_all();
        }
      }
    }
  }
}

void XenoInterface::dispatch_loop() {
  for (;;) {
    std::optional<Item> item;
    StatusCallback scb;
    EventCallback ecb;
    {
      std::unique_lock<std::mutex> lock(queue_mutex_);
      queue_cv_.wait(lock, [&] { return dispatch_stop_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping and drained
      item = std::move(queue_.front());
      queue_.pop_front();
      scb = status_cb_;
      ecb = event_cb_;
    }
    try {
      if (const auto* status = std::get_if<Status>(&*item)) {
        if (scb) scb(*status);
      } else if (ecb) {
        ecb(std::get<Event>(*item));
      }
    } catch (...) {
      ++callback_errors_;  // a broken callback must not stop the chair's I/O
    }
  }
}

}  // namespace xenocan
