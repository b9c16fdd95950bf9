// The Xeno protocol engine as a pure state machine: frames and clock ticks
// in, frames to send and events out.  No I/O and no clock of its own (the
// caller passes `now` in seconds, monotonic), so every rule is testable
// step by step; XenoInterface runs it on a transport.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "xenocan/codec.hpp"

namespace xenocan {

struct Status {
  double stamp = 0.0;  // `now` of the snapshot [s]
  int gear = 0;        // 1..max_gear; 0 = not known yet
  bool stopped = true;  // zero motion is being sent: stop input, or autonomous without a fresh command
  bool autonomous_mode_enabled = false;
  int battery_percentage = -1;  // -1 = not reported yet
  double battery_voltage = std::nan("");
  bool charger_attached = false;
  bool light_on = false;
  bool hazard_light_on = false;
  bool left_blinker_on = false;
  bool right_blinker_on = false;
  uint8_t indicators_raw = 0;
  bool can_connected = false;       // transport open and a frame within bus_silence_timeout
  bool can_transfer_error = false;  // the last send or receive failed
  uint32_t frames_received = 0;     // well-formed frames of known ids
  uint32_t frames_malformed = 0;    // wrong length/payload for a known id, or no CAN frame at all
  uint32_t frames_unknown = 0;      // ids the profile does not know: ignored
  uint32_t frames_sent = 0;
  uint32_t send_errors = 0;
  uint32_t reconnects = 0;          // times the transport was opened (the first open counts)
  uint32_t error_frames = 0;        // CAN error frames (bus-off, controller problems): a transfer error
  // details
  bool stop_input = true;        // set_stop()
  bool command_fresh = false;    // a command newer than command_timeout
  bool joystick_redirected = false;  // the joystick is heard on the redirected id
  bool gear_settling = false;
  int user_angular = 0;  // the physical joystick's last reading [%]
  int user_linear = 0;
  int command_angular = 0;  // the last command [%], before clipping to the no-reverse rule
  int command_linear = 0;
};

enum class EventKind {
  mode_changed,        // value 1: autonomous, 0: user
  horn_pressed,        // a debounced horn press (toggles the mode)
  gear_changed,        // value: the reported gear
  gear_pressed,        // we pressed "next gear" (value: the gear then reported)
  light_button,        // a light button frame
  light_changed,       // value 1: on
  indicators_changed,  // value: raw indicator byte
  battery_changed,     // value: percent
  controller_reset,    // NMT start: all state reset
  joystick_redirect_sent,  // value: the id the joystick was told to use
  joystick_redirected,     // the joystick is heard on the redirected id
  bus_lost,            // text: why
  bus_restored,
  transfer_error,      // text: the error
  // Control-panel input (the driver's hands), for the GUI and the recorder:
  user_joystick,       // the physical joystick's deflection changed in user mode (angular, linear [%])
  gear_button,         // the panel's mode/gear button was pressed (a 0x091 we did not send); value: gear before
};
const char* event_name(EventKind kind);

struct Event {
  EventKind kind;
  int value = 0;
  double stamp = 0.0;
  std::string text;
  int angular = 0;  // user_joystick: deflection [%], + = left
  int linear = 0;   // user_joystick: deflection [%], + = forward
};

class XenoProtocol {
 public:
  explicit XenoProtocol(Profile profile = Profile());

  // One received frame; returns the frames to send at once.
  std::vector<Frame> on_frame(const Frame& frame, double now);
  // Something arrived that is no CAN frame (hostile datagram, bad dlc).
  void on_garbage(double now);
  // Timers (keep-alive, gear hold, horn release, bus silence); call often (>= 50 Hz).
  std::vector<Frame> on_tick(double now);
  // What the transport did: results of sends and receives, open/closed.
  void on_sent(bool ok, const std::string& error, double now);
  void on_receive_error(const std::string& error, double now);
  void on_transport_open(bool open, double now);

  // Command as a fraction of full deflection in [-1, 1] (+ = left, + = forward; clipped),
  // like the sensor_msgs/Joy axes; non-finite values -> std::invalid_argument.
  void set_command(double angular, double linear, double now);
  void set_stop(bool stop);
  // Frames that hand the chair back to its joystick (move it to the active id).
  std::vector<Frame> shutdown_frames() const;
  // The last 0x081 frame sent was zero motion (or none was sent yet).
  bool last_motion_zero() const { return last_motion_zero_; }

  Status status(double now) const;
  std::vector<Event> take_events();
  const Codec& codec() const { return codec_; }

 private:
  void reset_chair_state();
  void emit(EventKind kind, int value, double now, std::string text = "");
  void report_user_joystick(int angular, int linear, double now);
  Frame motion_frame(double now);
  bool command_fresh(double now) const;
  bool connected(double now) const;

  // The profile lives in codec_ only, reached through p(): a reference member
  // to it would dangle in a copy or a moved-to protocol (the copy test checks).
  const Profile& p() const { return codec_.profile(); }

  Codec codec_;
  // chair state
  bool autonomous_ = false;
  int gear_ = 0;
  double gear_settle_until_ = -1e18;
  bool gear_press_pending_ = false;
  double gear_pressed_at_ = -1e18;
  bool horn_down_ = false;
  double horn_last_ = -1e18;
  bool light_down_ = false;
  double light_last_ = -1e18;
  bool light_on_ = false;
  uint8_t indicators_ = 0;
  int battery_percent_ = -1;
  double battery_voltage_ = std::nan("");
  bool charger_ = false;
  bool redirected_ = false;
  double redirect_sent_at_ = -1e18;
  int user_angular_ = 0, user_linear_ = 0;
  Frame user_frame_;
  bool joystick_reported_ = false;  // a user_joystick event went out since the last mode change
  int reported_angular_ = 0, reported_linear_ = 0;
  // inputs
  bool stop_;
  int cmd_angular_ = 0, cmd_linear_ = 0;
  double cmd_time_ = -1e18;
  // bus
  bool open_ = false;
  double last_rx_ = -1e18;
  bool was_connected_ = false;
  bool transfer_error_ = false;
  double next_keep_alive_ = -1e18;
  bool last_motion_zero_ = true;
  Status counters_;
  std::deque<Event> events_;
};

}  // namespace xenocan
