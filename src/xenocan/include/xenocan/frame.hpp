// A classic CAN frame and its 16-byte Linux `struct can_frame` wire layout.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace xenocan {

// Flags of `can_id` in <linux/can.h>; repeated here so the UDP transport and
// the codec build where the kernel headers lack AF_CAN.
constexpr uint32_t kEffFlag = 0x80000000u;  // extended (29-bit) identifier
constexpr uint32_t kRtrFlag = 0x40000000u;  // remote transmission request
constexpr uint32_t kErrFlag = 0x20000000u;  // error message frame
constexpr uint32_t kSffMask = 0x000007FFu;
constexpr uint32_t kEffMask = 0x1FFFFFFFu;
constexpr std::size_t kWireSize = 16;  // sizeof(struct can_frame)

struct Frame {
  uint32_t id = 0;  // 11-bit or 29-bit identifier, flags stripped
  bool extended = false;
  bool remote = false;
  bool error = false;
  uint8_t dlc = 0;  // 0..8
  std::array<uint8_t, 8> data{};

  Frame() = default;
  // Throws std::invalid_argument for an id beyond 11 (or 29) bits or more than 8 bytes.
  Frame(uint32_t id, const uint8_t* bytes, std::size_t len, bool extended = false);

  bool operator==(const Frame& other) const;
  bool operator!=(const Frame& other) const { return !(*this == other); }
  // candump style: "081#0000006400030000" (extended ids with 8 hex digits).
  std::string str() const;
};

using Wire = std::array<uint8_t, kWireSize>;

// The `struct can_frame` bytes: can_id in host byte order (as the kernel
// and SocketCAN-over-UDP bridges use it), dlc, 3 padding bytes, 8 data bytes.
Wire to_wire(const Frame& frame);
// Parses a datagram; std::nullopt for a wrong size, dlc > 8 or an id with
// bits above its 11/29-bit range.
std::optional<Frame> from_wire(const uint8_t* bytes, std::size_t len);

}  // namespace xenocan
