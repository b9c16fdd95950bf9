#include "xenocan/profile.hpp"

#include <cmath>
#include <map>
#include <stdexcept>

namespace xenocan {

std::vector<Frame> Profile::default_keep_alive() {
  auto f = [](uint32_t id, uint8_t b0, uint8_t b1) {
    const uint8_t d[8] = {b0, b1, 0, 0, 0, 0, 0, 0};
    return Frame(id, d, 8);
  };
  return {f(0x672, 0x07, 0x01), f(0x671, 0x00, 0x01), f(0x672, 0x07, 0x00), f(0x671, 0x00, 0x00)};
}

void Profile::validate() const {
  auto bad = [](const std::string& what) { throw std::invalid_argument("chair profile: " + what); };
  std::map<uint32_t, std::string> ids;
  auto id = [&](uint32_t v, const char* field) {
    if (v > kSffMask) bad(std::string(field) + " must be an 11-bit id, got " + std::to_string(v));
    auto it = ids.find(v);
    if (it != ids.end()) bad(std::string(field) + " uses the same id as " + it->second);
    ids[v] = field;
  };
  id(joystick_active_id, "joystick_active_id");
  id(joystick_redirected_id, "joystick_redirected_id");
  id(sdo_id, "sdo_id");
  id(gear_button_id, "gear_button_id");
  id(gear_report_id, "gear_report_id");
  id(light_button_id, "light_button_id");
  id(horn_id, "horn_id");
  id(battery_id, "battery_id");
  id(indicators_id, "indicators_id");
  id(nmt_id, "nmt_id");
  for (const Frame& f : keep_alive_frames) {
    if (f.extended || f.id > kSffMask) bad("keep_alive frames need 11-bit ids");
    auto it = ids.find(f.id);
    if (it != ids.end() && it->second != "keep_alive_frames") {
      bad("keep_alive frame id " + std::to_string(f.id) + " is also " + it->second);
    }
    ids[f.id] = "keep_alive_frames";
  }
  if (joystick_redirected_id > 0xFF || joystick_active_id > 0xFF) {
    bad("the redirection SDO carries one id byte: joystick ids must be <= 0xFF");
  }
  if (joystick_tail.size() > 6) bad("joystick_tail holds at most 6 bytes");
  if (sdo_redirect_prefix.size() != 4) bad("sdo_redirect_prefix must be 4 bytes");
  if (gear_button_payload.size() > 8) bad("gear_button_payload holds at most 8 bytes");
  if (nmt_start_prefix.empty() || nmt_start_prefix.size() > 8) bad("nmt_start_prefix must be 1..8 bytes");
  auto byte = [&](int v, const char* field) {
    if (v < 0 || v > 7) bad(std::string(field) + " must be a byte index 0..7");
  };
  byte(gear_report_byte, "gear_report_byte");
  byte(horn_byte, "horn_byte");
  byte(indicators_byte, "indicators_byte");
  if (max_gear < 1 || max_gear > 255) bad("max_gear must be 1..255");
  if (autonomous_gear < 1 || autonomous_gear > max_gear) bad("autonomous_gear must be 1..max_gear");
  auto period = [&](double v, const char* field, double lo) {
    if (!std::isfinite(v) || v < lo || v > 60.0) bad(std::string(field) + " must be a time in seconds, got " + std::to_string(v));
  };
  period(keep_alive_period, "keep_alive_period", 0.01);
  period(command_timeout, "command_timeout", 0.001);
  period(horn_release, "horn_release", 0.0);
  period(gear_settle, "gear_settle", 0.0);
  period(gear_press_retry, "gear_press_retry", 0.01);
  period(redirect_retry, "redirect_retry", 0.0);
  period(bus_silence_timeout, "bus_silence_timeout", 0.01);
  period(reconnect_period, "reconnect_period", 0.01);
  period(status_period, "status_period", 0.005);
}

}  // namespace xenocan
