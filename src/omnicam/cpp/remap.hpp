// Bilinear remapping through precomputed tables (unwrapping, 4.5.1).
#pragma once
#include <cstddef>
#include <cstdint>

namespace omnicam {

// out[y, x, k] = image sampled bilinearly at (map_x[y, x], map_y[y, x]) for
// each of `channels`; samples whose 2 x 2 neighbourhood leaves the image
// read 0 there (like cv2.BORDER_CONSTANT), and NaN coordinates give 0.
template <typename T>
void remap_bilinear(const T* image, size_t h, size_t w, size_t channels, const float* map_x,
                    const float* map_y, size_t out_h, size_t out_w, T* out);

}  // namespace omnicam
