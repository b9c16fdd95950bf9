// Bilinear remapping through precomputed tables (unwrapping, 4.5.1).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace omnicam {

// A remap table turned, once, into what sampling needs: for every output
// pixel the offset of its top-left neighbour in the source padded by one
// zero pixel on every side, and the two fractions in 1/2048 px.  Applying
// it is then branch-free: four loads and integer (uint8) or float blends.
// Coordinates outside (-1, w) x (-1, h), and NaN, read 0 (like
// cv2.BORDER_CONSTANT); a neighbour outside the image counts as 0.
class RemapPlan {
 public:
  static constexpr int kBits = 11;
  static constexpr int kOne = 1 << kBits;

  RemapPlan(const float* map_x, const float* map_y, size_t out_h, size_t out_w, size_t src_h, size_t src_w);

  size_t out_h() const { return out_h_; }
  size_t out_w() const { return out_w_; }
  size_t src_h() const { return src_h_; }
  size_t src_w() const { return src_w_; }

  // image: src_h x src_w x channels; out: out_h x out_w x channels.
  void apply(const uint8_t* image, size_t channels, uint8_t* out) const;
  void apply(const float* image, size_t channels, float* out) const;

 private:
  template <typename T>
  void pad(const T* image, size_t channels, std::vector<T>& padded) const;

  size_t out_h_, out_w_, src_h_, src_w_;
  std::vector<uint32_t> offset_;  // into the padded image, in pixels
  std::vector<uint16_t> fx_, fy_;
};

}  // namespace omnicam
