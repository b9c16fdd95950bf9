#include "xenocan/protocol.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace xenocan {

const char* event_name(EventKind k) {
  switch (k) {
    case EventKind::mode_changed: return "mode_changed";
    case EventKind::horn_pressed: return "horn_pressed";
    case EventKind::gear_changed: return "gear_changed";
    case EventKind::gear_pressed: return "gear_pressed";
    case EventKind::light_button: return "light_button";
    case EventKind::light_changed: return "light_changed";
    case EventKind::indicators_changed: return "indicators_changed";
    case EventKind::battery_changed: return "battery_changed";
    case EventKind::controller_reset: return "controller_reset";
    case EventKind::joystick_redirect_sent: return "joystick_redirect_sent";
    case EventKind::joystick_redirected: return "joystick_redirected";
    case EventKind::bus_lost: return "bus_lost";
    case EventKind::bus_restored: return "bus_restored";
    case EventKind::transfer_error: return "transfer_error";
    case EventKind::user_joystick: return "user_joystick";
    case EventKind::gear_button: return "gear_button";
  }
  return "?";
}

namespace {
constexpr std::size_t kEventLimit = 1024;  // nobody reading events must not grow memory
}

XenoProtocol::XenoProtocol(Profile profile)
    : codec_(std::move(profile)), stop_(codec_.profile().start_stopped) {
  counters_.frames_received = counters_.frames_malformed = counters_.frames_unknown = 0;
}

void XenoProtocol::emit(EventKind kind, int value, double now, std::string text) {
  if (events_.size() >= kEventLimit) events_.pop_front();
  events_.push_back(Event{kind, value, now, std::move(text)});
}

// Deflection changes only (a held joystick is one event), and only while the driver drives.
void XenoProtocol::report_user_joystick(int angular, int linear, double now) {
  if (autonomous_) return;
  if (joystick_reported_ && angular == reported_angular_ && linear == reported_linear_) return;
  joystick_reported_ = true;
  reported_angular_ = angular;
  reported_linear_ = linear;
  if (events_.size() >= kEventLimit) events_.pop_front();
  Event e{EventKind::user_joystick, 0, now, ""};
  e.angular = angular;
  e.linear = linear;
  events_.push_back(std::move(e));
}

std::vector<Event> XenoProtocol::take_events() {
  std::vector<Event> out(events_.begin(), events_.end());
  events_.clear();
  return out;
}

void XenoProtocol::reset_chair_state() {
  autonomous_ = false;
  gear_ = 0;
  gear_settle_until_ = -1e18;
  gear_press_pending_ = false;
  gear_pressed_at_ = -1e18;
  horn_down_ = light_down_ = false;
  horn_last_ = light_last_ = -1e18;
  light_on_ = false;
  indicators_ = 0;
  battery_percent_ = -1;
  battery_voltage_ = std::nan("");
  charger_ = false;
  redirected_ = false;
  redirect_sent_at_ = -1e18;
  user_angular_ = user_linear_ = 0;
  joystick_reported_ = false;
  cmd_angular_ = cmd_linear_ = 0;
  cmd_time_ = -1e18;  // a command from before the reset never drives the restarted chair
}

bool XenoProtocol::command_fresh(double now) const { return now - cmd_time_ <= p().command_timeout; }

bool XenoProtocol::connected(double now) const { return open_ && now - last_rx_ <= p().bus_silence_timeout; }

void XenoProtocol::set_command(double angular, double linear, double now) {
  if (!std::isfinite(angular) || !std::isfinite(linear)) {
    throw std::invalid_argument("command must be finite, got (" + std::to_string(angular) + ", " +
                                std::to_string(linear) + ")");
  }
  cmd_angular_ = static_cast<int>(std::lround(std::clamp(angular, -1.0, 1.0) * 100.0));
  cmd_linear_ = static_cast<int>(std::lround(std::clamp(linear, -1.0, 1.0) * 100.0));
  cmd_time_ = now;
}

void XenoProtocol::set_stop(bool stop) { stop_ = stop; }

Frame XenoProtocol::motion_frame(double now) {
  const bool settling = now < gear_settle_until_;
  if (stop_ || settling) return codec_.joystick(p().joystick_active_id, 0, 0);
  if (!autonomous_) return Frame(p().joystick_active_id, user_frame_.data.data(), user_frame_.dlc);
  if (gear_ != p().autonomous_gear || !command_fresh(now)) return codec_.joystick(p().joystick_active_id, 0, 0);
  int linear = p().allow_reverse ? cmd_linear_ : std::max(cmd_linear_, 0);
  return codec_.joystick(p().joystick_active_id, cmd_angular_, linear);
}

std::vector<Frame> XenoProtocol::on_frame(const Frame& frame, double now) {
  std::vector<Frame> out;
  if (frame.error) {  // the CAN controller reports trouble (SocketCAN error frame)
    ++counters_.error_frames;
    on_receive_error("CAN error frame " + frame.str(), now);
    return out;
  }
  Decoded d = codec_.decode(frame);
  if (d.kind == Kind::unknown) {
    ++counters_.frames_unknown;
    return out;
  }
  if (d.kind == Kind::malformed) {
    ++counters_.frames_malformed;
    return out;
  }
  ++counters_.frames_received;
  last_rx_ = now;
  transfer_error_ = false;
  switch (d.kind) {
    case Kind::joystick_active:
      // We never hear our own frames (CAN and UDP don't echo them): this is
      // the joystick still on the id the power module obeys.  Move it.
      redirected_ = false;
      report_user_joystick(d.angular, d.linear, now);  // not redirected yet: the driver drives directly
      if (now - redirect_sent_at_ >= p().redirect_retry) {
        out.push_back(codec_.sdo_redirect(p().joystick_redirected_id));
        redirect_sent_at_ = now;
        emit(EventKind::joystick_redirect_sent, static_cast<int>(p().joystick_redirected_id), now);
      }
      break;
    case Kind::joystick_redirected:
      if (!redirected_) emit(EventKind::joystick_redirected, static_cast<int>(frame.id), now);
      redirected_ = true;
      user_angular_ = d.angular;
      user_linear_ = d.linear;
      user_frame_ = frame;
      report_user_joystick(d.angular, d.linear, now);
      out.push_back(motion_frame(now));  // one 0x081 per 0x084: the cadence the power module expects
      last_motion_zero_ = out.back().data[0] == 0 && out.back().data[1] == 0;
      break;
    case Kind::gear_report:
      gear_press_pending_ = false;
      if (d.gear != gear_) {
        gear_ = d.gear;
        gear_settle_until_ = now + p().gear_settle;
        emit(EventKind::gear_changed, gear_, now);
      }
      break;
    case Kind::horn:
      if (d.pressed) {
        if (!horn_down_) {
          horn_down_ = true;
          autonomous_ = !autonomous_;
          joystick_reported_ = false;  // back in user mode: report the deflection afresh
          emit(EventKind::horn_pressed, 1, now);
          emit(EventKind::mode_changed, autonomous_ ? 1 : 0, now);
        }
        horn_last_ = now;
      }
      break;
    case Kind::light_button:
      emit(EventKind::light_button, 0, now);
      if (!light_down_) {
        light_down_ = true;
        light_on_ = !light_on_;
        emit(EventKind::light_changed, light_on_ ? 1 : 0, now);
      }
      light_last_ = now;
      break;
    case Kind::battery:
      if (d.battery_percent != battery_percent_) emit(EventKind::battery_changed, d.battery_percent, now);
      battery_percent_ = d.battery_percent;
      battery_voltage_ = d.battery_voltage;
      charger_ = d.charger_attached;
      break;
    case Kind::indicators:
      if (d.indicators_raw != indicators_) emit(EventKind::indicators_changed, d.indicators_raw, now);
      indicators_ = d.indicators_raw;
      break;
    case Kind::nmt:
      if (d.start) {
        const bool was_autonomous = autonomous_;
        reset_chair_state();
        emit(EventKind::controller_reset, 0, now);
        if (was_autonomous) emit(EventKind::mode_changed, 0, now);
      }
      break;
    case Kind::gear_button:
      // We never hear our own frames: this press came from the panel.
      emit(EventKind::gear_button, gear_, now);
      break;
    case Kind::sdo:
    case Kind::keep_alive:
    case Kind::unknown:
    case Kind::malformed:
      break;  // others' traffic on known ids: nothing to do
  }
  return out;
}

void XenoProtocol::on_garbage(double) { ++counters_.frames_malformed; }

std::vector<Frame> XenoProtocol::on_tick(double now) {
  std::vector<Frame> out;
  if (horn_down_ && now - horn_last_ > p().horn_release) horn_down_ = false;
  if (light_down_ && now - light_last_ > p().horn_release) light_down_ = false;
  const bool up = connected(now);
  if (up != was_connected_) {
    emit(up ? EventKind::bus_restored : EventKind::bus_lost, 0, now,
         up ? "" : (open_ ? "no frame for " + std::to_string(p().bus_silence_timeout) + " s" : "transport closed"));
    was_connected_ = up;
  }
  if (!open_) return out;
  if (!p().keep_alive_frames.empty() && now >= next_keep_alive_) {
    out.insert(out.end(), p().keep_alive_frames.begin(), p().keep_alive_frames.end());
    // On a fixed grid (no drift); a late tick sends once, not a burst per missed period.
    next_keep_alive_ = std::max(next_keep_alive_ + p().keep_alive_period, now);
  }
  // Gear hold: one press at a time, each answered by a report (or retried).
  if (autonomous_ && gear_ != p().autonomous_gear && now >= gear_settle_until_ &&
      (!gear_press_pending_ || now - gear_pressed_at_ >= p().gear_press_retry)) {
    out.push_back(codec_.gear_button());
    gear_press_pending_ = true;
    gear_pressed_at_ = now;
    emit(EventKind::gear_pressed, gear_, now);
  }
  return out;
}

void XenoProtocol::on_sent(bool ok, const std::string& error, double now) {
  if (ok) {
    ++counters_.frames_sent;
    transfer_error_ = false;
  } else {
    ++counters_.send_errors;
    if (!transfer_error_) emit(EventKind::transfer_error, 0, now, error);
    transfer_error_ = true;
  }
}

void XenoProtocol::on_receive_error(const std::string& error, double now) {
  if (!transfer_error_) emit(EventKind::transfer_error, 0, now, error);
  transfer_error_ = true;
}

void XenoProtocol::on_transport_open(bool open, double now) {
  if (open && !open_) {
    ++counters_.reconnects;
    next_keep_alive_ = now;
  }
  open_ = open;
}

std::vector<Frame> XenoProtocol::shutdown_frames() const {
  return {codec_.sdo_redirect(p().joystick_active_id)};
}

Status XenoProtocol::status(double now) const {
  Status s = counters_;
  s.stamp = now;
  s.gear = gear_;
  s.autonomous_mode_enabled = autonomous_;
  s.command_fresh = command_fresh(now);
  s.gear_settling = now < gear_settle_until_;
  s.stop_input = stop_;
  s.stopped = stop_ || (autonomous_ && (!s.command_fresh || gear_ != p().autonomous_gear || s.gear_settling));
  s.battery_percentage = battery_percent_;
  s.battery_voltage = battery_voltage_;
  s.charger_attached = charger_;
  s.light_on = light_on_;
  s.indicators_raw = indicators_;
  s.left_blinker_on = (indicators_ & p().left_blinker_mask) != 0;
  s.right_blinker_on = (indicators_ & p().right_blinker_mask) != 0;
  s.hazard_light_on = (indicators_ & p().hazard_mask) != 0;
  s.can_connected = connected(now);
  s.can_transfer_error = transfer_error_;
  s.joystick_redirected = redirected_;
  s.user_angular = user_angular_;
  s.user_linear = user_linear_;
  s.command_angular = cmd_angular_;
  s.command_linear = cmd_linear_;
  return s;
}

}  // namespace xenocan
