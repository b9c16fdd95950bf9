// AVX2 kernels: 32 aligned bytes per step (kernels_simd.inc).  PLD counts
// equal bytes (vpcmpeqb gives -1 per equal byte, subtracted from the
// counter); unequal = compared - equal.  Compiled with -mavx2
// (CMakeLists.txt); called only when the CPU reports AVX2.
#include <immintrin.h>

#include "kernels.hpp"

namespace omnicam {
namespace kernels {
namespace {
#include "kernels_generic.inc"

struct V256 {
  using reg = __m256i;
  static constexpr size_t kBytes = 32;
  static reg zero() { return _mm256_setzero_si256(); }
  static reg load(const uint8_t* p) { return _mm256_load_si256(reinterpret_cast<const __m256i*>(p)); }
  static void store(uint8_t* p, reg a) { _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), a); }
  static reg loadu(const uint8_t* p) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)); }
  static reg set1(uint8_t b) { return _mm256_set1_epi8(char(b)); }
  static reg unequal_vec(size_t rows, reg counted) { return _mm256_sub_epi8(set1(uint8_t(rows)), counted); }
  static reg min_u8(reg a, reg b) { return _mm256_min_epu8(a, b); }
  static reg adds_u8(reg a, reg b) { return _mm256_adds_epu8(a, b); }
  static reg subs_u8(reg a, reg b) { return _mm256_subs_epu8(a, b); }
  using mask = __m256i;  // 0xff per lane that is set
  static mask lt(reg a, reg b) {  // no unsigned byte compare in AVX2: a < b iff max(a, b) != a
    return _mm256_xor_si256(_mm256_cmpeq_epi8(_mm256_max_epu8(a, b), a), _mm256_set1_epi8(-1));
  }
  static mask mor(mask a, mask b) { return _mm256_or_si256(a, b); }
  static reg blend(mask m, reg a, reg b) { return _mm256_blendv_epi8(a, b, m); }
  static reg min_where(mask m, reg a, reg b) { return _mm256_blendv_epi8(a, _mm256_min_epu8(a, b), m); }
  static reg sad(reg a, reg b) { return _mm256_sad_epu8(a, b); }
  static reg add64(reg a, reg b) { return _mm256_add_epi64(a, b); }
  static uint64_t hsum64(reg v) {
    const __m128i s = _mm_add_epi64(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
    return uint64_t(_mm_cvtsi128_si64(s)) + uint64_t(_mm_extract_epi64(s, 1));
  }
  static reg count(reg counter, reg x, reg y) { return _mm256_sub_epi8(counter, _mm256_cmpeq_epi8(x, y)); }
  static uint64_t unequal(size_t compared, uint64_t counted) { return compared - counted; }
};

#include "kernels_simd.inc"

// Float kernels with the generic ones' arithmetic (kernels_generic.inc): each
// element widened to double, 16 partial sums, lane l taking elements
// k + l, summed in lane order at the end, so the results are bit-identical to
// every other path.  The lanes live in four __m256d per snapshot; two
// snapshots share each widened query load (four would not fit the 16
// registers).
template <bool Square>
inline __m256d f32_term(__m256d a, const float* b) {
  const __m256d d = _mm256_sub_pd(a, _mm256_cvtps_pd(_mm_load_ps(b)));
  if (Square) return _mm256_mul_pd(d, d);
  return _mm256_andnot_pd(_mm256_set1_pd(-0.0), d);
}

inline double lane_order_sum(const __m256d (&acc)[4]) {
  alignas(32) double lanes[16];
  for (size_t i = 0; i < 4; ++i) _mm256_store_pd(lanes + 4 * i, acc[i]);
  double total = 0;
  for (size_t l = 0; l < 16; ++l) total += lanes[l];
  return total;
}

template <bool Square>
void avx2_curve_f32(const float* q, const float* snaps, size_t n, size_t width, double* out) {
  for (size_t s = 0; s < width; ++s) {
    const float* a = q + s * n;
    for (size_t g = 0; g < kGroup; g += 2) {
      const float *b0 = snaps + g * n, *b1 = b0 + n;
      __m256d x[4], y[4];
      for (size_t i = 0; i < 4; ++i) x[i] = y[i] = _mm256_setzero_pd();
      for (size_t k = 0; k < n; k += 16) {
        for (size_t i = 0; i < 4; ++i) {
          const __m256d av = _mm256_cvtps_pd(_mm_load_ps(a + k + 4 * i));
          x[i] = _mm256_add_pd(x[i], f32_term<Square>(av, b0 + k + 4 * i));
          y[i] = _mm256_add_pd(y[i], f32_term<Square>(av, b1 + k + 4 * i));
        }
      }
      out[g * width + s] = lane_order_sum(x);
      out[(g + 1) * width + s] = lane_order_sum(y);
    }
  }
}

void avx2_sad_f32(const float* q, const float* s, size_t n, size_t w, double* out) { avx2_curve_f32<false>(q, s, n, w, out); }
void avx2_ssd_f32(const float* q, const float* s, size_t n, size_t w, double* out) { avx2_curve_f32<true>(q, s, n, w, out); }

// PLD on uint16 labels: 16 lanes per step, equal lanes counted in 16-bit
// counters (vpcmpeqw gives -1 per equal lane), widened to 32 bits by vpmaddwd
// before they can pass 32767; unequal = compared - equal.
inline uint64_t hsum_epi32(__m256i v) {
  alignas(32) int32_t l[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(l), v);
  uint64_t t = 0;
  for (int32_t x : l) t += uint64_t(uint32_t(x));
  return t;
}

void avx2_pld_u16(const uint16_t* q, const uint16_t* snaps, size_t n, size_t width, uint64_t* out) {
  const __m256i ones = _mm256_set1_epi16(1);
  for (size_t s = 0; s < width; ++s) {
    const uint16_t* a = q + s * n;
    for (size_t g = 0; g < kGroup; ++g) {
      const uint16_t* b = snaps + g * n;
      __m256i counter = _mm256_setzero_si256(), total = counter;
      size_t since = 0;
      for (size_t k = 0; k < n; k += 16) {
        const __m256i x = _mm256_load_si256(reinterpret_cast<const __m256i*>(a + k));
        const __m256i y = _mm256_load_si256(reinterpret_cast<const __m256i*>(b + k));
        counter = _mm256_sub_epi16(counter, _mm256_cmpeq_epi16(x, y));
        if (++since == 32767) {
          total = _mm256_add_epi32(total, _mm256_madd_epi16(counter, ones));
          counter = _mm256_setzero_si256();
          since = 0;
        }
      }
      total = _mm256_add_epi32(total, _mm256_madd_epi16(counter, ones));
      out[g * width + s] = n - hsum_epi32(total);
    }
  }
}

// Float32 estimates of the float curves (kernels.hpp, CurveF32Estimate): one
// 8-lane float32 sum per snapshot, |a - b| or (a - b)^2 rounded per element.
inline float hsum_ps(__m256 v) {
  alignas(32) float l[8];
  _mm256_store_ps(l, v);
  float t = 0;
  for (float x : l) t += x;
  return t;
}

template <bool Square>
inline __m256 f32_estimate_term(__m256 a, const float* b) {
  const __m256 d = _mm256_sub_ps(a, _mm256_load_ps(b));
  if (Square) return _mm256_mul_ps(d, d);
  return _mm256_andnot_ps(_mm256_set1_ps(-0.0f), d);
}

template <bool Square>
void avx2_curve_f32_estimate(const float* q, const float* snaps, size_t n, size_t width, float* out) {
  const float *b0 = snaps, *b1 = snaps + n, *b2 = snaps + 2 * n, *b3 = snaps + 3 * n;
  for (size_t s = 0; s < width; ++s) {
    const float* a = q + s * n;
    __m256 c0 = _mm256_setzero_ps(), c1 = c0, c2 = c0, c3 = c0;
    for (size_t k = 0; k < n; k += 8) {
      const __m256 x = _mm256_load_ps(a + k);
      c0 = _mm256_add_ps(c0, f32_estimate_term<Square>(x, b0 + k));
      c1 = _mm256_add_ps(c1, f32_estimate_term<Square>(x, b1 + k));
      c2 = _mm256_add_ps(c2, f32_estimate_term<Square>(x, b2 + k));
      c3 = _mm256_add_ps(c3, f32_estimate_term<Square>(x, b3 + k));
    }
    out[s] = hsum_ps(c0);
    out[width + s] = hsum_ps(c1);
    out[2 * width + s] = hsum_ps(c2);
    out[3 * width + s] = hsum_ps(c3);
  }
}

// SAD on uint16 values below 32768: |a - b| = max - min fits a signed 16-bit
// lane, vpmaddwd adds lane pairs into 32-bit sums (<= 65534 each), widened
// to 64 bits before 65536 steps could pass 2^32.
void avx2_sad_u16(const uint16_t* q, const uint16_t* snaps, size_t n, size_t width, uint64_t* out) {
  const __m256i ones = _mm256_set1_epi16(1);
  for (size_t s = 0; s < width; ++s) {
    const uint16_t* a = q + s * n;
    for (size_t g = 0; g < kGroup; ++g) {
      const uint16_t* b = snaps + g * n;
      __m256i acc = _mm256_setzero_si256();
      uint64_t total = 0;
      size_t since = 0;
      for (size_t k = 0; k < n; k += 16) {
        const __m256i x = _mm256_load_si256(reinterpret_cast<const __m256i*>(a + k));
        const __m256i y = _mm256_load_si256(reinterpret_cast<const __m256i*>(b + k));
        const __m256i d = _mm256_sub_epi16(_mm256_max_epu16(x, y), _mm256_min_epu16(x, y));
        acc = _mm256_add_epi32(acc, _mm256_madd_epi16(d, ones));
        if (++since == 65535) {
          total += hsum_epi32(acc);
          acc = _mm256_setzero_si256();
          since = 0;
        }
      }
      out[g * width + s] = total + hsum_epi32(acc);
    }
  }
}

}  // namespace

const Table& avx2_table() {
  static const Table t{"avx2", simd_sad_u8<V256>, g_ssd_u8, simd_pld_u8<V256>, avx2_pld_u16, avx2_sad_f32, avx2_ssd_f32,
                       nullptr, nullptr, nullptr,
                       g_columns_sad_u8, simd_off_route_pld_u8<V256>, avx2_sad_u16,
                       avx2_curve_f32_estimate<false>, avx2_curve_f32_estimate<true>};
  return t;
}

}  // namespace kernels
}  // namespace omnicam
