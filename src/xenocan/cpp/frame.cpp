#include "xenocan/frame.hpp"

#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace xenocan {

Frame::Frame(uint32_t id_, const uint8_t* bytes, std::size_t len, bool extended_)
    : id(id_), extended(extended_) {
  if (id_ > (extended_ ? kEffMask : kSffMask)) {
    throw std::invalid_argument("CAN id out of range for its format: " + std::to_string(id_));
  }
  if (len > 8) {
    throw std::invalid_argument("a classic CAN frame holds at most 8 bytes, got " +
                                std::to_string(len));
  }
  dlc = static_cast<uint8_t>(len);
  if (len > 0) std::memcpy(data.data(), bytes, len);
}

bool Frame::operator==(const Frame& o) const {
  return id == o.id && extended == o.extended && remote == o.remote && error == o.error &&
         dlc == o.dlc && std::memcmp(data.data(), o.data.data(), dlc) == 0;
}

std::string Frame::str() const {
  char buf[40];
  int n = std::snprintf(buf, sizeof buf, extended ? "%08X#" : "%03X#", id);
  std::string out(buf, static_cast<std::size_t>(n));
  if (remote) return out + "R";
  for (int i = 0; i < dlc; ++i) {
    std::snprintf(buf, sizeof buf, "%02X", data[static_cast<std::size_t>(i)]);
    out += buf;
  }
  return out;
}

Wire to_wire(const Frame& f) {
  Wire w{};
  uint32_t can_id = f.id | (f.extended ? kEffFlag : 0) | (f.remote ? kRtrFlag : 0) |
                    (f.error ? kErrFlag : 0);
  std::memcpy(w.data(), &can_id, 4);
  w[4] = f.dlc;
  std::memcpy(w.data() + 8, f.data.data(), 8);
  return w;
}

std::optional<Frame> from_wire(const uint8_t* bytes, std::size_t len) {
  if (len != kWireSize) return std::nullopt;
  uint32_t can_id;
  std::memcpy(&can_id, bytes, 4);
  Frame f;
  f.extended = (can_id & kEffFlag) != 0;
  f.remote = (can_id & kRtrFlag) != 0;
  f.error = (can_id & kErrFlag) != 0;
  f.id = can_id & kEffMask;
  if (!f.extended && !f.error && f.id > kSffMask) return std::nullopt;
  if (bytes[4] > 8) return std::nullopt;
  f.dlc = bytes[4];
  std::memcpy(f.data.data(), bytes + 8, 8);
  // Bytes past the dlc carry no meaning; zero them so equal frames compare equal.
  for (std::size_t i = f.dlc; i < 8; ++i) f.data[i] = 0;
  return f;
}

}  // namespace xenocan
