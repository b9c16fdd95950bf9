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

// PLD counts equal bytes in per-byte counters (vpcmpeqb gives -1 per equal
// byte, subtracted from the counter) and folds them into 64-bit sums with
// vpsadbw before they can wrap at 255; unequal = compared - equal.
inline __m256i count_eq(__m256i counter, __m256i x, const uint8_t* b) {
  return _mm256_sub_epi8(counter, _mm256_cmpeq_epi8(x, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b))));
}

inline __m256i fold(__m256i total, __m256i& counter) {
  total = _mm256_add_epi64(total, _mm256_sad_epu8(counter, _mm256_setzero_si256()));
  counter = _mm256_setzero_si256();
  return total;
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
    __m256i c0 = _mm256_setzero_si256(), c1 = c0, c2 = c0, c3 = c0;
    __m256i t0 = c0, t1 = c0, t2 = c0, t3 = c0;
    unsigned since_fold = 0;
    for (size_t k = 0; k < full; k += 32) {
      const __m256i x = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(q + k));
      c0 = count_eq(c0, x, b0 + k);
      c1 = count_eq(c1, x, b1 + k);
      c2 = count_eq(c2, x, b2 + k);
      c3 = count_eq(c3, x, b3 + k);
      if (++since_fold == 255) {
        t0 = fold(t0, c0);
        t1 = fold(t1, c1);
        t2 = fold(t2, c2);
        t3 = fold(t3, c3);
        since_fold = 0;
      }
    }
    out[s] = full - hsum_epi64(fold(t0, c0)) + ne_tail(q, b0, full, n);
    out[s + 1] = full - hsum_epi64(fold(t1, c1)) + ne_tail(q, b1, full, n);
    out[s + 2] = full - hsum_epi64(fold(t2, c2)) + ne_tail(q, b2, full, n);
    out[s + 3] = full - hsum_epi64(fold(t3, c3)) + ne_tail(q, b3, full, n);
  }
  for (; s < width; ++s) {
    const uint8_t* b = s2 + s * step;
    __m256i c = _mm256_setzero_si256(), t = c;
    unsigned since_fold = 0;
    for (size_t k = 0; k < full; k += 32) {
      c = count_eq(c, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(q + k)), b + k);
      if (++since_fold == 255) {
        t = fold(t, c);
        since_fold = 0;
      }
    }
    out[s] = full - hsum_epi64(fold(t, c)) + ne_tail(q, b, full, n);
  }
}

}  // namespace

const Table& avx2_table() {
  static const Table t{"avx2", sad_u8, g_ssd_u8, pld_u8, g_pld_u16, g_sad_f32, g_ssd_f32};
  return t;
}

}  // namespace kernels
}  // namespace omnicam
