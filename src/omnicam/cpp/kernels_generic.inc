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
      // Chunks bounded so the 32-bit partial sums cannot overflow (op <= 65025).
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
[[maybe_unused]] void g_sad_f32(const float* q, const float* s, size_t n, size_t w, double* out) {
  generic_curve_f32<false>(q, s, n, w, out);
}
[[maybe_unused]] void g_ssd_f32(const float* q, const float* s, size_t n, size_t w, double* out) {
  generic_curve_f32<true>(q, s, n, w, out);
}
