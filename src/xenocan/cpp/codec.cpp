#include "xenocan/codec.hpp"

#include <algorithm>
#include <stdexcept>

namespace xenocan {

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::joystick_active: return "joystick_active";
    case Kind::joystick_redirected: return "joystick_redirected";
    case Kind::sdo: return "sdo";
    case Kind::gear_button: return "gear_button";
    case Kind::gear_report: return "gear_report";
    case Kind::light_button: return "light_button";
    case Kind::horn: return "horn";
    case Kind::battery: return "battery";
    case Kind::indicators: return "indicators";
    case Kind::nmt: return "nmt";
    case Kind::keep_alive: return "keep_alive";
    case Kind::unknown: return "unknown";
    case Kind::malformed: return "malformed";
  }
  return "?";
}

Codec::Codec(Profile profile) : profile_(std::move(profile)) {
  profile_.validate();
  const Profile& p = profile_;
  table_ = {{p.joystick_active_id, Kind::joystick_active},
            {p.joystick_redirected_id, Kind::joystick_redirected},
            {p.sdo_id, Kind::sdo},
            {p.gear_button_id, Kind::gear_button},
            {p.gear_report_id, Kind::gear_report},
            {p.light_button_id, Kind::light_button},
            {p.horn_id, Kind::horn},
            {p.battery_id, Kind::battery},
            {p.indicators_id, Kind::indicators},
            {p.nmt_id, Kind::nmt}};
  for (const Frame& f : p.keep_alive_frames) table_[f.id] = Kind::keep_alive;
}

Kind Codec::kind_of(uint32_t id) const {
  auto it = table_.find(id);
  return it == table_.end() ? Kind::unknown : it->second;
}

namespace {
Decoded malformed(const Frame& f, const std::string& why) {
  Decoded d;
  d.kind = Kind::malformed;
  d.reason = f.str() + ": " + why;
  return d;
}
bool starts_with(const Frame& f, const std::vector<uint8_t>& prefix) {
  if (f.dlc < prefix.size()) return false;
  return std::equal(prefix.begin(), prefix.end(), f.data.begin());
}
int8_t s8(uint8_t b) { return static_cast<int8_t>(b); }
}  // namespace

Decoded Codec::decode(const Frame& f) const {
  Decoded d;
  if (f.extended || f.remote || f.error) {
    d.reason = f.str() + ": " + (f.error ? "error frame" : f.remote ? "remote frame" : "extended id");
    return d;  // another controller family, or bus errors: nothing of ours
  }
  d.kind = kind_of(f.id);
  const Profile& p = profile_;
  switch (d.kind) {
    case Kind::unknown:
      d.reason = f.str() + ": id not in the chair profile";
      return d;
    case Kind::joystick_active:
    case Kind::joystick_redirected:
      if (f.dlc < 2) return malformed(f, "joystick frame needs 2 bytes");
      d.angular = s8(f.data[0]);
      d.linear = s8(f.data[1]);
      if (std::abs(d.angular) > 100 || std::abs(d.linear) > 100) {
        return malformed(f, "joystick value beyond -100..100");
      }
      return d;
    case Kind::sdo:
      if (f.dlc < 5) return malformed(f, "SDO needs at least 5 bytes");
      d.redirect = starts_with(f, p.sdo_redirect_prefix);
      d.new_id = f.data[4];
      return d;
    case Kind::gear_button:
    case Kind::light_button:
    case Kind::keep_alive:
      return d;
    case Kind::gear_report:
      if (f.dlc <= p.gear_report_byte) return malformed(f, "gear report too short");
      d.gear = f.data[static_cast<std::size_t>(p.gear_report_byte)];
      if (d.gear > p.max_gear) return malformed(f, "gear beyond max_gear");
      return d;
    case Kind::horn:
      if (f.dlc <= p.horn_byte) return malformed(f, "horn frame too short");
      d.pressed = f.data[static_cast<std::size_t>(p.horn_byte)] == p.horn_pressed_value;
      return d;
    case Kind::battery: {
      if (f.dlc < 4) return malformed(f, "battery frame needs 4 bytes");
      d.battery_percent = s8(f.data[0]);
      if (d.battery_percent < 0 || d.battery_percent > 100) return malformed(f, "battery percent beyond 0..100");
      int16_t centi = static_cast<int16_t>((f.data[1] << 8) | f.data[2]);
      if (centi < 0) return malformed(f, "negative battery voltage");
      d.battery_voltage = centi / 100.0;
      d.charger_attached = f.data[3] != 0;
      return d;
    }
    case Kind::indicators:
      if (f.dlc <= p.indicators_byte) return malformed(f, "indicator frame too short");
      d.indicators_raw = f.data[static_cast<std::size_t>(p.indicators_byte)];
      d.left_blinker = (d.indicators_raw & p.left_blinker_mask) != 0;
      d.right_blinker = (d.indicators_raw & p.right_blinker_mask) != 0;
      d.hazard = (d.indicators_raw & p.hazard_mask) != 0;
      return d;
    case Kind::nmt:
      if (f.dlc < 1) return malformed(f, "NMT frame is empty");
      d.start = starts_with(f, p.nmt_start_prefix);
      return d;
    case Kind::malformed:
      break;
  }
  return d;
}

namespace {
Frame make(uint32_t id, const std::vector<uint8_t>& bytes) { return Frame(id, bytes.data(), bytes.size()); }
}  // namespace

Frame Codec::joystick(uint32_t id, int angular, int linear) const {
  std::vector<uint8_t> b = {static_cast<uint8_t>(static_cast<int8_t>(std::clamp(angular, -100, 100))),
                            static_cast<uint8_t>(static_cast<int8_t>(std::clamp(linear, -100, 100)))};
  b.insert(b.end(), profile_.joystick_tail.begin(), profile_.joystick_tail.end());
  return make(id, b);
}

Frame Codec::sdo_redirect(uint32_t new_id) const {
  if (new_id > 0xFF) throw std::invalid_argument("the redirection SDO carries one id byte");
  std::vector<uint8_t> b = profile_.sdo_redirect_prefix;
  b.insert(b.end(), {static_cast<uint8_t>(new_id), 0, 0, 0});
  return make(profile_.sdo_id, b);
}

Frame Codec::gear_button() const { return make(profile_.gear_button_id, profile_.gear_button_payload); }

Frame Codec::gear_report(int gear) const {
  if (gear < 0 || gear > profile_.max_gear) throw std::invalid_argument("gear beyond 0..max_gear");
  std::vector<uint8_t> b(8, 0);
  b[static_cast<std::size_t>(profile_.gear_report_byte)] = static_cast<uint8_t>(gear);
  return make(profile_.gear_report_id, b);
}

Frame Codec::light_button() const { return make(profile_.light_button_id, std::vector<uint8_t>(8, 0)); }

Frame Codec::horn(bool pressed) const {
  std::vector<uint8_t> b(8, 0);
  if (pressed) b[static_cast<std::size_t>(profile_.horn_byte)] = profile_.horn_pressed_value;
  return make(profile_.horn_id, b);
}

Frame Codec::battery(int percent, double voltage, bool charger) const {
  if (percent < 0 || percent > 100) throw std::invalid_argument("battery percent beyond 0..100");
  long centi = std::lround(voltage * 100.0);
  if (!(centi >= 0 && centi <= 32767)) throw std::invalid_argument("battery voltage beyond 0..327.67 V");
  return make(profile_.battery_id, {static_cast<uint8_t>(percent), static_cast<uint8_t>(centi >> 8),
                                    static_cast<uint8_t>(centi & 0xFF), static_cast<uint8_t>(charger ? 1 : 0),
                                    0, 0, 0, 0});
}

Frame Codec::indicators(bool left, bool right, bool hazard) const {
  std::vector<uint8_t> b(8, 0);
  b[static_cast<std::size_t>(profile_.indicators_byte)] = static_cast<uint8_t>(
      (left ? profile_.left_blinker_mask : 0) | (right ? profile_.right_blinker_mask : 0) |
      (hazard ? profile_.hazard_mask : 0));
  return make(profile_.indicators_id, b);
}

Frame Codec::nmt_start() const {
  std::vector<uint8_t> b = profile_.nmt_start_prefix;
  b.resize(8, 0);  // "01 03 01 ..." padded to a full frame
  return make(profile_.nmt_id, b);
}

}  // namespace xenocan
