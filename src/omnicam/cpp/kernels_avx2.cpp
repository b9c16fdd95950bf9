// AVX2 kernels: 32 bytes per step, four shifts per pass so each query load
// feeds four snapshot comparisons.  Compiled with -mavx2 (CMakeLists.txt);
// called only when the CPU reports AVX2.
#include <immintrin.h>

#include "kernels.hpp"

namespace omnicam {
namespace kernels {
namespace {
#include "kernels_generic.inc"

inline uint64_t hsum_epi64(__m256i v) {
  const __m128i s = _mm_add_epi64(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
  return uint64_t(_mm_cvtsi128_si64(s)) + uint64_t(_mm_extract_epi64(s, 1));
}

inline uint64_t sad_tail(const uint8_t* q, const uint8_t* b, size_t from, size_t n) {
  uint64_t t = 0;
  for (size_t k = from; k < n; ++k) t += q[k] > b[k] ? q[k] - b[k] : b[k] - q[k];
  return t;
}

inline uint64_t ne_tail(const uint8_t* q, const uint8_t* b, size_t from, size_t n) {
  uint64_t t = 0;
  for (size_t k = from; k < n; ++k) t += q[k] != b[k];
  return t;
}

void sad_u8(const uint8_t* q, const uint8_t* s2, size_t n, size_t step, size_t width,
            uint64_t* out) {
  const size_t full = n & ~size_t(31);
  size_t s = 0;
  for (; s + 4 <= width; s += 4) {
    const uint8_t* b0 = s2 + s * step;
    const uint8_t* b1 = b0 + step;
    const uint8_t* b2 = b1 + step;
    const uint8_t* b3 = b2 + step;
    __m256i a0 = _mm256_setzero_si256(), a1 = a0, a2 = a0, a3 = a0;
    for (size_t k = 0; k < full; k += 32) {
      const __m256i x = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(q + k));
      a0 = _mm256_add_epi64(a0, _mm256_sad_epu8(x, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b0 + k))));
      a1 = _mm256_add_epi64(a1, _mm256_sad_epu8(x, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b1 + k))));
      a2 = _mm256_add_epi64(a2, _mm256_sad_epu8(x, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b2 + k))));
      a3 = _mm256_add_epi64(a3, _mm256_sad_epu8(x, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b3 + k))));
    }
    out[s] = hsum_epi64(a0) + sad_tail(q, b0, full, n);
    out[s + 1] = hsum_epi64(a1) + sad_tail(q, b1, full, n);
    out[s + 2] = hsum_epi64(a2) + sad_tail(q, b2, full, n);
    out[s + 3] = hsum_epi64(a3) + sad_tail(q, b3, full, n);
  }
  for (; s < width; ++s) {
    const uint8_t* b = s2 + s * step;
    __m256i a = _mm256_setzero_si256();
    for (size_t k = 0; k < full; k += 32)
      a = _mm256_add_epi64(a, _mm256_sad_epu8(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(q + k)),
                                              _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b + k))));
    out[s] = hsum_epi64(a) + sad_tail(q, b, full, n);
  }
}

inline uint64_t eq_count(__m256i x, const uint8_t* b) {
  const __m256i y = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b));
  return uint64_t(_mm_popcnt_u32(uint32_t(_mm256_movemask_epi8(_mm256_cmpeq_epi8(x, y)))));
}

void pld_u8(const uint8_t* q, const uint8_t* s2, size_t n, size_t step, size_t width,
            uint64_t* out) {
  const size_t full = n & ~size_t(31);
  size_t s = 0;
  for (; s + 4 <= width; s += 4) {
    const uint8_t* b0 = s2 + s * step;
    const uint8_t* b1 = b0 + step;
    const uint8_t* b2 = b1 + step;
    const uint8_t* b3 = b2 + step;
    uint64_t e0 = 0, e1 = 0, e2 = 0, e3 = 0;
    for (size_t k = 0; k < full; k += 32) {
      const __m256i x = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(q + k));
      e0 += eq_count(x, b0 + k);
      e1 += eq_count(x, b1 + k);
      e2 += eq_count(x, b2 + k);
      e3 += eq_count(x, b3 + k);
    }
    out[s] = full - e0 + ne_tail(q, b0, full, n);
    out[s + 1] = full - e1 + ne_tail(q, b1, full, n);
    out[s + 2] = full - e2 + ne_tail(q, b2, full, n);
    out[s + 3] = full - e3 + ne_tail(q, b3, full, n);
  }
  for (; s < width; ++s) {
    const uint8_t* b = s2 + s * step;
    uint64_t e = 0;
    for (size_t k = 0; k < full; k += 32)
      e += eq_count(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(q + k)), b + k);
    out[s] = full - e + ne_tail(q, b, full, n);
  }
}

}  // namespace

const Table& avx2_table() {
  static const Table t{"avx2", sad_u8, g_ssd_u8, pld_u8, g_pld_u16, g_sad_f32, g_ssd_f32};
  return t;
}

}  // namespace kernels
}  // namespace omnicam
