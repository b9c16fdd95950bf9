// AVX-512BW kernels: 64 bytes per step (vpsadbw / vpcmpneqb into a mask),
// the tail through a masked load instead of a scalar loop, and four shifts
// per pass so each query load feeds four snapshot comparisons.  Compiled
// with -mavx512f -mavx512bw (CMakeLists.txt); called only when the CPU
// reports both.
#include <immintrin.h>

#include "kernels.hpp"

namespace omnicam {
namespace kernels {
namespace {
#include "kernels_generic.inc"

inline __m512i load(const uint8_t* p) { return _mm512_loadu_si512(p); }

void sad_u8(const uint8_t* q, const uint8_t* s2, size_t n, size_t step, size_t width,
            uint64_t* out) {
  const size_t full = n & ~size_t(63);
  const __mmask64 tail = (n & 63) ? (~0ULL >> (64 - (n & 63))) : 0;
  size_t s = 0;
  for (; s + 4 <= width; s += 4) {
    const uint8_t* b0 = s2 + s * step;
    const uint8_t* b1 = b0 + step;
    const uint8_t* b2 = b1 + step;
    const uint8_t* b3 = b2 + step;
    __m512i a0 = _mm512_setzero_si512(), a1 = a0, a2 = a0, a3 = a0;
    for (size_t k = 0; k < full; k += 64) {
      const __m512i x = load(q + k);
      a0 = _mm512_add_epi64(a0, _mm512_sad_epu8(x, load(b0 + k)));
      a1 = _mm512_add_epi64(a1, _mm512_sad_epu8(x, load(b1 + k)));
      a2 = _mm512_add_epi64(a2, _mm512_sad_epu8(x, load(b2 + k)));
      a3 = _mm512_add_epi64(a3, _mm512_sad_epu8(x, load(b3 + k)));
    }
    if (tail) {
      // Masked-off bytes load as zero on both sides and add nothing.
      const __m512i x = _mm512_maskz_loadu_epi8(tail, q + full);
      a0 = _mm512_add_epi64(a0, _mm512_sad_epu8(x, _mm512_maskz_loadu_epi8(tail, b0 + full)));
      a1 = _mm512_add_epi64(a1, _mm512_sad_epu8(x, _mm512_maskz_loadu_epi8(tail, b1 + full)));
      a2 = _mm512_add_epi64(a2, _mm512_sad_epu8(x, _mm512_maskz_loadu_epi8(tail, b2 + full)));
      a3 = _mm512_add_epi64(a3, _mm512_sad_epu8(x, _mm512_maskz_loadu_epi8(tail, b3 + full)));
    }
    out[s] = uint64_t(_mm512_reduce_add_epi64(a0));
    out[s + 1] = uint64_t(_mm512_reduce_add_epi64(a1));
    out[s + 2] = uint64_t(_mm512_reduce_add_epi64(a2));
    out[s + 3] = uint64_t(_mm512_reduce_add_epi64(a3));
  }
  for (; s < width; ++s) {
    const uint8_t* b = s2 + s * step;
    __m512i a = _mm512_setzero_si512();
    for (size_t k = 0; k < full; k += 64) a = _mm512_add_epi64(a, _mm512_sad_epu8(load(q + k), load(b + k)));
    if (tail)
      a = _mm512_add_epi64(a, _mm512_sad_epu8(_mm512_maskz_loadu_epi8(tail, q + full),
                                              _mm512_maskz_loadu_epi8(tail, b + full)));
    out[s] = uint64_t(_mm512_reduce_add_epi64(a));
  }
}

// PLD counts unequal bytes in per-byte counters (a masked add of 1 after
// vpcmpneqb: as cheap as vpsadbw) and folds them into 64-bit sums with
// vpsadbw before they can wrap at 255.
inline __m512i count_ne(__m512i counter, __m512i x, __m512i y, __m512i one) {
  return _mm512_mask_add_epi8(counter, _mm512_cmpneq_epi8_mask(x, y), counter, one);
}

inline __m512i fold(__m512i total, __m512i& counter) {
  total = _mm512_add_epi64(total, _mm512_sad_epu8(counter, _mm512_setzero_si512()));
  counter = _mm512_setzero_si512();
  return total;
}

void pld_u8(const uint8_t* q, const uint8_t* s2, size_t n, size_t step, size_t width,
            uint64_t* out) {
  const size_t full = n & ~size_t(63);
  const __mmask64 tail = (n & 63) ? (~0ULL >> (64 - (n & 63))) : 0;
  const __m512i one = _mm512_set1_epi8(1);
  size_t s = 0;
  for (; s + 4 <= width; s += 4) {
    const uint8_t* b0 = s2 + s * step;
    const uint8_t* b1 = b0 + step;
    const uint8_t* b2 = b1 + step;
    const uint8_t* b3 = b2 + step;
    __m512i c0 = _mm512_setzero_si512(), c1 = c0, c2 = c0, c3 = c0;
    __m512i t0 = c0, t1 = c0, t2 = c0, t3 = c0;
    unsigned since_fold = 0;
    for (size_t k = 0; k < full; k += 64) {
      const __m512i x = load(q + k);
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
    if (tail) {
      // Masked-off bytes are 0 on both sides: equal, so they count nothing.
      const __m512i x = _mm512_maskz_loadu_epi8(tail, q + full);
      c0 = count_ne(c0, x, _mm512_maskz_loadu_epi8(tail, b0 + full), one);
      c1 = count_ne(c1, x, _mm512_maskz_loadu_epi8(tail, b1 + full), one);
      c2 = count_ne(c2, x, _mm512_maskz_loadu_epi8(tail, b2 + full), one);
      c3 = count_ne(c3, x, _mm512_maskz_loadu_epi8(tail, b3 + full), one);
    }
    out[s] = uint64_t(_mm512_reduce_add_epi64(fold(t0, c0)));
    out[s + 1] = uint64_t(_mm512_reduce_add_epi64(fold(t1, c1)));
    out[s + 2] = uint64_t(_mm512_reduce_add_epi64(fold(t2, c2)));
    out[s + 3] = uint64_t(_mm512_reduce_add_epi64(fold(t3, c3)));
  }
  for (; s < width; ++s) {
    const uint8_t* b = s2 + s * step;
    __m512i c = _mm512_setzero_si512(), t = c;
    unsigned since_fold = 0;
    for (size_t k = 0; k < full; k += 64) {
      c = count_ne(c, load(q + k), load(b + k), one);
      if (++since_fold == 255) {
        t = fold(t, c);
        since_fold = 0;
      }
    }
    if (tail) c = count_ne(c, _mm512_maskz_loadu_epi8(tail, q + full), _mm512_maskz_loadu_epi8(tail, b + full), one);
    out[s] = uint64_t(_mm512_reduce_add_epi64(fold(t, c)));
  }
}

}  // namespace

const Table& avx512_table() {
  static const Table t{"avx512", sad_u8, g_ssd_u8, pld_u8, g_pld_u16, g_sad_f32, g_ssd_f32};
  return t;
}

}  // namespace kernels
}  // namespace omnicam
