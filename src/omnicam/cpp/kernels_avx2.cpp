// AVX2 kernels: 32 aligned bytes per step; each query load is compared with
// kGroup = 4 snapshots.  SAD is one vpsadbw per 32 bytes; PLD counts equal
// bytes in byte lanes (vpcmpeqb gives -1 per equal byte, subtracted from the
// counter) folded into 64-bit sums with vpsadbw before they can wrap at 255;
// unequal = compared - equal.  Compiled with -mavx2 (CMakeLists.txt); called
// only when the CPU reports AVX2.
#include <immintrin.h>

#include "kernels.hpp"

namespace omnicam {
namespace kernels {
namespace {
#include "kernels_generic.inc"

static_assert(kGroup == 4, "the kernels below are unrolled for 4 snapshots");

inline __m256i load(const uint8_t* p) { return _mm256_load_si256(reinterpret_cast<const __m256i*>(p)); }

inline uint64_t hsum_epi64(__m256i v) {
  const __m128i s = _mm_add_epi64(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
  return uint64_t(_mm_cvtsi128_si64(s)) + uint64_t(_mm_extract_epi64(s, 1));
}

void sad_u8(const uint8_t* q, const uint8_t* snaps, size_t n, size_t width, uint64_t* out) {
  const uint8_t *b0 = snaps, *b1 = snaps + n, *b2 = snaps + 2 * n, *b3 = snaps + 3 * n;
  for (size_t s = 0; s < width; ++s) {
    const uint8_t* a = q + s * n;
    __m256i a0 = _mm256_setzero_si256(), a1 = a0, a2 = a0, a3 = a0;
    for (size_t k = 0; k < n; k += 32) {
      const __m256i x = load(a + k);
      a0 = _mm256_add_epi64(a0, _mm256_sad_epu8(x, load(b0 + k)));
      a1 = _mm256_add_epi64(a1, _mm256_sad_epu8(x, load(b1 + k)));
      a2 = _mm256_add_epi64(a2, _mm256_sad_epu8(x, load(b2 + k)));
      a3 = _mm256_add_epi64(a3, _mm256_sad_epu8(x, load(b3 + k)));
    }
    out[s] = hsum_epi64(a0);
    out[width + s] = hsum_epi64(a1);
    out[2 * width + s] = hsum_epi64(a2);
    out[3 * width + s] = hsum_epi64(a3);
  }
}

inline __m256i count_eq(__m256i counter, __m256i x, __m256i y) {
  return _mm256_sub_epi8(counter, _mm256_cmpeq_epi8(x, y));
}

inline __m256i fold(__m256i total, __m256i& counter) {
  total = _mm256_add_epi64(total, _mm256_sad_epu8(counter, _mm256_setzero_si256()));
  counter = _mm256_setzero_si256();
  return total;
}

void pld_u8(const uint8_t* q, const uint8_t* snaps, size_t n, size_t width, uint64_t* out) {
  const uint8_t *b0 = snaps, *b1 = snaps + n, *b2 = snaps + 2 * n, *b3 = snaps + 3 * n;
  for (size_t s = 0; s < width; ++s) {
    const uint8_t* a = q + s * n;
    __m256i c0 = _mm256_setzero_si256(), c1 = c0, c2 = c0, c3 = c0;
    __m256i t0 = c0, t1 = c0, t2 = c0, t3 = c0;
    unsigned since_fold = 0;
    for (size_t k = 0; k < n; k += 32) {
      const __m256i x = load(a + k);
      c0 = count_eq(c0, x, load(b0 + k));
      c1 = count_eq(c1, x, load(b1 + k));
      c2 = count_eq(c2, x, load(b2 + k));
      c3 = count_eq(c3, x, load(b3 + k));
      if (++since_fold == 255) {
        t0 = fold(t0, c0);
        t1 = fold(t1, c1);
        t2 = fold(t2, c2);
        t3 = fold(t3, c3);
        since_fold = 0;
      }
    }
    out[s] = n - hsum_epi64(fold(t0, c0));
    out[width + s] = n - hsum_epi64(fold(t1, c1));
    out[2 * width + s] = n - hsum_epi64(fold(t2, c2));
    out[3 * width + s] = n - hsum_epi64(fold(t3, c3));
  }
}

}  // namespace

const Table& avx2_table() {
  static const Table t{"avx2", sad_u8, g_ssd_u8, pld_u8, g_pld_u16, g_sad_f32, g_ssd_f32};
  return t;
}

}  // namespace kernels
}  // namespace omnicam
