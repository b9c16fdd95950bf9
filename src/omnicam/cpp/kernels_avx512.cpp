// AVX-512BW kernels: 64 aligned bytes per step; each query load is compared
// with kGroup = 4 snapshots.  SAD is one vpsadbw per 64 bytes; PLD counts
// unequal bytes in byte lanes (vpcmpneqb into a mask, a masked add of 1) and
// folds them into 64-bit sums with vpsadbw before they can wrap at 255.
// Compiled with -mavx512f -mavx512bw (CMakeLists.txt); called only when the
// CPU reports both.
#include <immintrin.h>

#include "kernels.hpp"

namespace omnicam {
namespace kernels {
namespace {
#include "kernels_generic.inc"

static_assert(kGroup == 4, "the kernels below are unrolled for 4 snapshots");

inline __m512i load(const uint8_t* p) { return _mm512_load_si512(p); }

void sad_u8(const uint8_t* q, const uint8_t* snaps, size_t n, size_t width, uint64_t* out) {
  const uint8_t *b0 = snaps, *b1 = snaps + n, *b2 = snaps + 2 * n, *b3 = snaps + 3 * n;
  for (size_t s = 0; s < width; ++s) {
    const uint8_t* a = q + s * n;
    __m512i a0 = _mm512_setzero_si512(), a1 = a0, a2 = a0, a3 = a0;
    for (size_t k = 0; k < n; k += 64) {
      const __m512i x = load(a + k);
      a0 = _mm512_add_epi64(a0, _mm512_sad_epu8(x, load(b0 + k)));
      a1 = _mm512_add_epi64(a1, _mm512_sad_epu8(x, load(b1 + k)));
      a2 = _mm512_add_epi64(a2, _mm512_sad_epu8(x, load(b2 + k)));
      a3 = _mm512_add_epi64(a3, _mm512_sad_epu8(x, load(b3 + k)));
    }
    out[s] = uint64_t(_mm512_reduce_add_epi64(a0));
    out[width + s] = uint64_t(_mm512_reduce_add_epi64(a1));
    out[2 * width + s] = uint64_t(_mm512_reduce_add_epi64(a2));
    out[3 * width + s] = uint64_t(_mm512_reduce_add_epi64(a3));
  }
}

inline __m512i count_ne(__m512i counter, __m512i x, __m512i y, __m512i one) {
  return _mm512_mask_add_epi8(counter, _mm512_cmpneq_epi8_mask(x, y), counter, one);
}

inline __m512i fold(__m512i total, __m512i& counter) {
  total = _mm512_add_epi64(total, _mm512_sad_epu8(counter, _mm512_setzero_si512()));
  counter = _mm512_setzero_si512();
  return total;
}

void pld_u8(const uint8_t* q, const uint8_t* snaps, size_t n, size_t width, uint64_t* out) {
  const uint8_t *b0 = snaps, *b1 = snaps + n, *b2 = snaps + 2 * n, *b3 = snaps + 3 * n;
  const __m512i one = _mm512_set1_epi8(1);
  for (size_t s = 0; s < width; ++s) {
    const uint8_t* a = q + s * n;
    __m512i c0 = _mm512_setzero_si512(), c1 = c0, c2 = c0, c3 = c0;
    __m512i t0 = c0, t1 = c0, t2 = c0, t3 = c0;
    unsigned since_fold = 0;
    for (size_t k = 0; k < n; k += 64) {
      const __m512i x = load(a + k);
      c0 = count_ne(c0, x, load(b0 + k), one);
      c1 = count_ne(c1, x, load(b1 + k), one);
      c2 = count_ne(c2, x, load(b2 + k), one);
      c3 = count_ne(c3, x, load(b3 + k), one);
      if (++since_fold == 255) {
        t0 = fold(t0, c0);
        t1 = fold(t1, c1);
        t2 = fold(t2, c2);
        t3 = fold(t3, c3);
        since_fold = 0;
      }
    }
    out[s] = uint64_t(_mm512_reduce_add_epi64(fold(t0, c0)));
    out[width + s] = uint64_t(_mm512_reduce_add_epi64(fold(t1, c1)));
    out[2 * width + s] = uint64_t(_mm512_reduce_add_epi64(fold(t2, c2)));
    out[3 * width + s] = uint64_t(_mm512_reduce_add_epi64(fold(t3, c3)));
  }
}

}  // namespace

const Table& avx512_table() {
  static const Table t{"avx512", sad_u8, g_ssd_u8, pld_u8, g_pld_u16, g_sad_f32, g_ssd_f32};
  return t;
}

}  // namespace kernels
}  // namespace omnicam
