#include "remap.hpp"

#include <cmath>
#include <type_traits>

namespace omnicam {

template <typename T>
void remap_bilinear(const T* image, size_t h, size_t w, size_t channels, const float* map_x,
                    const float* map_y, size_t out_h, size_t out_w, T* out) {
  const long H = long(h), W = long(w);
  for (size_t k = 0; k < out_h * out_w; ++k) {
    const float x = map_x[k], y = map_y[k];
    T* o = out + k * channels;
    if (!(x > -1.0f && y > -1.0f && x < float(W) && y < float(H))) {  // also catches NaN
      for (size_t c = 0; c < channels; ++c) o[c] = T(0);
      continue;
    }
    const long x0 = long(std::floor(x)), y0 = long(std::floor(y));
    const float fx = x - float(x0), fy = y - float(y0);
    const float w00 = (1 - fx) * (1 - fy), w01 = fx * (1 - fy), w10 = (1 - fx) * fy, w11 = fx * fy;
    const bool in_x0 = x0 >= 0, in_x1 = x0 + 1 < W, in_y0 = y0 >= 0, in_y1 = y0 + 1 < H;
    for (size_t c = 0; c < channels; ++c) {
      auto px = [&](bool ok, long yy, long xx) {
        return ok ? float(image[(size_t(yy) * w + size_t(xx)) * channels + c]) : 0.0f;
      };
      const float v = w00 * px(in_y0 && in_x0, y0, x0) + w01 * px(in_y0 && in_x1, y0, x0 + 1) +
                      w10 * px(in_y1 && in_x0, y0 + 1, x0) + w11 * px(in_y1 && in_x1, y0 + 1, x0 + 1);
      if (std::is_integral<T>::value) {
        const float r = std::nearbyint(v);
        o[c] = T(r < 0 ? 0 : (r > 255 ? 255 : r));
      } else {
        o[c] = T(v);
      }
    }
  }
}

template void remap_bilinear<uint8_t>(const uint8_t*, size_t, size_t, size_t, const float*, const float*,
                                      size_t, size_t, uint8_t*);
template void remap_bilinear<float>(const float*, size_t, size_t, size_t, const float*, const float*, size_t,
                                    size_t, float*);

}  // namespace omnicam
