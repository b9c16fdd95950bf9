#include "remap.hpp"

#include <cmath>
#include <cstring>

namespace omnicam {

RemapPlan::RemapPlan(const float* map_x, const float* map_y, size_t out_h, size_t out_w, size_t src_h,
                     size_t src_w)
    : out_h_(out_h), out_w_(out_w), src_h_(src_h), src_w_(src_w) {
  const size_t n = out_h * out_w, pw = src_w + 2;
  offset_.resize(n);
  fx_.resize(n);
  fy_.resize(n);
  for (size_t k = 0; k < n; ++k) {
    const double x = map_x[k], y = map_y[k];
    if (!(x > -1.0 && y > -1.0 && x < double(src_w) && y < double(src_h))) {  // also NaN
      offset_[k] = 0;  // the padded corner, which is 0; fractions 0 use it alone
      fx_[k] = fy_[k] = 0;
      continue;
    }
    // Padded coordinates are x + 1, y + 1; quantise, then split.
    long qx = std::lround((x + 1.0) * kOne), qy = std::lround((y + 1.0) * kOne);
    long x0 = qx >> kBits, y0 = qy >> kBits;
    long fx = qx & (kOne - 1), fy = qy & (kOne - 1);
    if (x0 > long(src_w)) { x0 = long(src_w); fx = kOne - 1; }  // rounding up to w + 1 at the far edge
    if (y0 > long(src_h)) { y0 = long(src_h); fy = kOne - 1; }
    offset_[k] = uint32_t(size_t(y0) * pw + size_t(x0));
    fx_[k] = uint16_t(fx);
    fy_[k] = uint16_t(fy);
  }
}

template <typename T>
void RemapPlan::pad(const T* image, size_t ch, std::vector<T>& padded) const {
  const size_t pw = src_w_ + 2;
  padded.assign((src_h_ + 2) * pw * ch, T(0));
  for (size_t i = 0; i < src_h_; ++i)
    std::memcpy(&padded[((i + 1) * pw + 1) * ch], image + i * src_w_ * ch, src_w_ * ch * sizeof(T));
}

void RemapPlan::apply(const uint8_t* image, size_t ch, uint8_t* out) const {
  std::vector<uint8_t> padded;
  pad(image, ch, padded);
  const uint8_t* p = padded.data();
  const size_t row = (src_w_ + 2) * ch, n = out_h_ * out_w_;
  for (size_t k = 0; k < n; ++k) {
    const uint8_t* a = p + size_t(offset_[k]) * ch;
    const uint32_t fx = fx_[k], fy = fy_[k], gx = kOne - fx, gy = kOne - fy;
    for (size_t c = 0; c < ch; ++c) {
      const uint32_t top = a[c] * gx + a[c + ch] * fx;
      const uint32_t bottom = a[row + c] * gx + a[row + c + ch] * fx;
      out[k * ch + c] = uint8_t((top * gy + bottom * fy + (1u << (2 * kBits - 1))) >> (2 * kBits));
    }
  }
}

void RemapPlan::apply(const float* image, size_t ch, float* out) const {
  std::vector<float> padded;
  pad(image, ch, padded);
  const float* p = padded.data();
  const size_t row = (src_w_ + 2) * ch, n = out_h_ * out_w_;
  const float s = 1.0f / kOne;
  for (size_t k = 0; k < n; ++k) {
    const float* a = p + size_t(offset_[k]) * ch;
    const float fx = fx_[k] * s, fy = fy_[k] * s;
    for (size_t c = 0; c < ch; ++c) {
      const float top = a[c] + fx * (a[c + ch] - a[c]);
      const float bottom = a[row + c] + fx * (a[row + c + ch] - a[row + c]);
      out[k * ch + c] = top + fy * (bottom - top);
    }
  }
}

}  // namespace omnicam
