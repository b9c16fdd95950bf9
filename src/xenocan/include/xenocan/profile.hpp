// The chair profile: CAN ids, byte layouts and timings of one chair and its
// controller firmware.  Defaults are the Otto Bock Xeno / Curtis enAble50 of
// the real ROSStuhl (docs/xenocan.md); a YAML file overrides any of them
// (xenocan.Profile.load in Python, format in docs/xenocan.md).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "xenocan/frame.hpp"

namespace xenocan {

struct Profile {
  std::string name = "xeno";

  // --- ids and layouts ---
  uint32_t joystick_active_id = 0x081;      // the id the power module obeys
  uint32_t joystick_redirected_id = 0x084;  // the "dummy" id the joystick is moved to
  // bytes 2.. of a joystick frame we synthesise (?)
  std::vector<uint8_t> joystick_tail = {0x00, 0x64, 0x00, 0x03, 0x00, 0x00};
  uint32_t sdo_id = 0x702;  // SDO write that changes the joystick's transmit id
  std::vector<uint8_t> sdo_redirect_prefix = {0x2B, 0x00, 0x30, 0x02};  // then id low byte, 00 00 00
  uint32_t gear_button_id = 0x091;
  std::vector<uint8_t> gear_button_payload = {0x08, 0, 0, 0, 0, 0, 0, 0};  // one press: next gear
  uint32_t gear_report_id = 0x092;
  int gear_report_byte = 2;
  int max_gear = 5;
  uint32_t light_button_id = 0x161;  // every frame is one button event (layout unknown)
  uint32_t horn_id = 0x662;
  int horn_byte = 1;
  uint8_t horn_pressed_value = 0x01;
  uint32_t battery_id = 0x7A0;  // percent, voltage x100 (int16 big-endian), charger
  uint32_t indicators_id = 0x0A2;
  // Layout unknown (docs/xenocan.md): decoded by these masks on one byte, raw kept in the status (?).
  int indicators_byte = 0;
  uint8_t left_blinker_mask = 0x01;
  uint8_t right_blinker_mask = 0x02;
  uint8_t hazard_mask = 0x04;
  uint32_t nmt_id = 0x000;
  std::vector<uint8_t> nmt_start_prefix = {0x01, 0x03, 0x01};  // the controller (re)started
  // Sent every keep_alive_period while running (?); their ids are "known" when received.
  std::vector<Frame> keep_alive_frames = default_keep_alive();
  double keep_alive_period = 1.0;

  // --- behaviour and timings [s] ---
  int autonomous_gear = 2;        // gear held while autonomous
  bool allow_reverse = false;     // the real chair was never reversed autonomously
  bool start_stopped = true;      // the Xeno starts stopped until set_stop(false)
  double command_timeout = 0.1;   // older commands count as none: zero motion (5 periods of a 50 Hz Joy)
  double horn_release = 0.51;     // a horn press ends after this long without pressed frames
  double gear_settle = 0.085;     // no motion this long after each gear report change
  double gear_press_retry = 0.5;  // press again when no gear report followed a press
  double redirect_retry = 0.1;    // least time between two redirection SDOs
  double bus_silence_timeout = 1.0;  // no frame this long: bus reported lost
  double reconnect_period = 0.5;  // between tries to reopen a failed transport
  double status_period = 0.1;     // status callback rate

  static std::vector<Frame> default_keep_alive();
  // Throws std::invalid_argument naming the first bad or conflicting field.
  void validate() const;
};

}  // namespace xenocan
