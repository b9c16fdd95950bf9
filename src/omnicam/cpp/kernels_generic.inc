// Plain C++ kernels, included by every kernels_*.cpp inside an anonymous
// namespace and compiled with that file's instruction set, so the compiler
// vectorises them for it.  Integer sums are exact, and the float kernels
// keep 16 independent partial sums in a fixed order (and the build forbids
// FMA contraction), so every instruction set gives bit-identical results.

template <typename T, typename Op>
inline void generic_curve_int(const T* q, const T* snaps, size_t n, size_t width, uint64_t* out, Op op) {
  for (size_t s = 0; s < width; ++s) {
    const T* a = q + s * n;
    for (size_t g = 0; g < kGroup; ++g) {
      const T* b = snaps + g * n;
      uint64_t total = 0;
      size_t k = 0;
      // Chunks bounded so the 32-bit partial sums cannot overflow (op <= 65535).
      while (k < n) {
        const size_t end = (n - k > 16384) ? k + 16384 : n;
        uint32_t acc = 0;
        for (; k < end; ++k) acc += op(a[k], b[k]);
        total += acc;
      }
      out[g * width + s] = total;
    }
  }
}

struct SadOp {
  inline uint32_t operator()(uint8_t a, uint8_t b) const {
    // This form is the one GCC recognises as psadbw.
    const int32_t d = int32_t(a) - int32_t(b);
    return uint32_t(d < 0 ? -d : d);
  }
};
struct SsdOp {
  inline uint32_t operator()(uint8_t a, uint8_t b) const {
    const int32_t d = int32_t(a) - int32_t(b);
    return uint32_t(d * d);
  }
};
struct SadOp16 {
  inline uint32_t operator()(uint16_t a, uint16_t b) const {
    const int32_t d = int32_t(a) - int32_t(b);
    return uint32_t(d < 0 ? -d : d);
  }
};
struct NeOp {
  template <typename T>
  inline uint32_t operator()(T a, T b) const { return a != b ? 1u : 0u; }
};

template <bool Square>
inline void generic_curve_f32(const float* q, const float* snaps, size_t n, size_t width, double* out) {
  constexpr size_t L = 16;  // n is a multiple of 16 floats (64 bytes)
  for (size_t s = 0; s < width; ++s) {
    const float* a = q + s * n;
    for (size_t g = 0; g < kGroup; ++g) {
      const float* b = snaps + g * n;
      double lanes[L] = {0};
      for (size_t k = 0; k < n; k += L) {
        for (size_t l = 0; l < L; ++l) {
          const double d = double(a[k + l]) - double(b[k + l]);
          lanes[l] += Square ? d * d : (d < 0 ? -d : d);
        }
      }
      double total = 0;
      for (size_t l = 0; l < L; ++l) total += lanes[l];
      out[g * width + s] = total;
    }
  }
}

[[maybe_unused]] void g_sad_u8(const uint8_t* q, const uint8_t* s, size_t n, size_t w, uint64_t* out) {
  generic_curve_int(q, s, n, w, out, SadOp());
}
[[maybe_unused]] void g_ssd_u8(const uint8_t* q, const uint8_t* s, size_t n, size_t w, uint64_t* out) {
  generic_curve_int(q, s, n, w, out, SsdOp());
}
[[maybe_unused]] void g_pld_u8(const uint8_t* q, const uint8_t* s, size_t n, size_t w, uint64_t* out) {
  generic_curve_int(q, s, n, w, out, NeOp());
}
[[maybe_unused]] void g_pld_u16(const uint16_t* q, const uint16_t* s, size_t n, size_t w, uint64_t* out) {
  generic_curve_int(q, s, n, w, out, NeOp());
}
[[maybe_unused]] void g_sad_u16(const uint16_t* q, const uint16_t* s, size_t n, size_t w, uint64_t* out) {
  generic_curve_int(q, s, n, w, out, SadOp16());
}
[[maybe_unused]] void g_sad_f32(const float* q, const float* s, size_t n, size_t w, double* out) {
  generic_curve_f32<false>(q, s, n, w, out);
}
[[maybe_unused]] void g_ssd_f32(const float* q, const float* s, size_t n, size_t w, double* out) {
  generic_curve_f32<true>(q, s, n, w, out);
}

// Off-route column sums (kernels.hpp, ColumnsU8): plain loops over the
// snapshot columns, which the compiler vectorises for the file's set.
template <typename Op>
inline void generic_columns_u8(const uint8_t* cur, const uint8_t* snap, size_t h, size_t wc, size_t ws_pad,
                               uint32_t* out, Op op) {
  for (size_t i = 0; i < wc; ++i) {
    uint32_t* o = out + i * ws_pad;
    for (size_t j = 0; j < ws_pad; ++j) o[j] = 0;
    for (size_t r = 0; r < h; ++r) {
      const uint8_t c = cur[i * h + r];
      const uint8_t* s = snap + r * ws_pad;
      for (size_t j = 0; j < ws_pad; ++j) o[j] += op(c, s[j]);
    }
  }
}

[[maybe_unused]] void g_columns_sad_u8(const uint8_t* cur, const uint8_t* snap, size_t h, size_t wc, size_t ws_pad,
                                       uint32_t* out) {
  generic_columns_u8(cur, snap, h, wc, ws_pad, out, SadOp());
}

// OffRoutePldU8 (kernels.hpp) in plain loops.
[[maybe_unused]] void g_off_route_pld_u8(const uint8_t* cur, size_t cur_stride, const uint8_t* snap,
                                         size_t snap_stride, const uint32_t* cols, size_t h, size_t wc, size_t ws,
                                         uint8_t* scratch, uint8_t* best, uint8_t* c0, uint8_t* c1) {
  for (size_t i = 0; i < wc; ++i) {
    for (size_t j = 0; j < ws; ++j) {
      unsigned n = 0;
      for (size_t r = 0; r < h; ++r) n += cur[r * cur_stride + i] != snap[r * snap_stride + cols[j]];
      scratch[j] = uint8_t(n);
    }
    size_t b = 0;
    for (size_t j = 1; j < ws; ++j)
      if (scratch[j] < scratch[b]) b = j;
    uint8_t second = 255;
    for (size_t j = 0; j < ws; ++j)
      if ((j + 1 < b || j > b + 1) && scratch[j] < second) second = scratch[j];
    best[i] = uint8_t(b);
    c0[i] = scratch[b];
    c1[i] = second;
  }
}
