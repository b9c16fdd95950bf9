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

inline uint64_t ne(__m512i x, __m512i y, __mmask64 m) {
  return uint64_t(_mm_popcnt_u64(_mm512_mask_cmpneq_epi8_mask(m, x, y)));
}

void pld_u8(const uint8_t* q, const uint8_t* s2, size_t n, size_t step, size_t width,
            uint64_t* out) {
  const size_t full = n & ~size_t(63);
  const __mmask64 tail = (n & 63) ? (~0ULL >> (64 - (n & 63))) : 0;
  const __mmask64 all = ~0ULL;
  size_t s = 0;
  for (; s + 4 <= width; s += 4) {
    const uint8_t* b0 = s2 + s * step;
    const uint8_t* b1 = b0 + step;
    const uint8_t* b2 = b1 + step;
    const uint8_t* b3 = b2 + step;
    uint64_t c0 = 0, c1 = 0, c2 = 0, c3 = 0;
    for (size_t k = 0; k < full; k += 64) {
      const __m512i x = load(q + k);
      c0 += ne(x, load(b0 + k), all);
      c1 += ne(x, load(b1 + k), all);
      c2 += ne(x, load(b2 + k), all);
      c3 += ne(x, load(b3 + k), all);
    }
    if (tail) {
      const __m512i x = _mm512_maskz_loadu_epi8(tail, q + full);
      c0 += ne(x, _mm512_maskz_loadu_epi8(tail, b0 + full), tail);
      c1 += ne(x, _mm512_maskz_loadu_epi8(tail, b1 + full), tail);
      c2 += ne(x, _mm512_maskz_loadu_epi8(tail, b2 + full), tail);
      c3 += ne(x, _mm512_maskz_loadu_epi8(tail, b3 + full), tail);
    }
    out[s] = c0;
    out[s + 1] = c1;
    out[s + 2] = c2;
    out[s + 3] = c3;
  }
  for (; s < width; ++s) {
    const uint8_t* b = s2 + s * step;
    uint64_t c = 0;
    for (size_t k = 0; k < full; k += 64) c += ne(load(q + k), load(b + k), all);
    if (tail) c += ne(_mm512_maskz_loadu_epi8(tail, q + full), _mm512_maskz_loadu_epi8(tail, b + full), tail);
    out[s] = c;
  }
}

}  // namespace

const Table& avx512_table() {
  static const Table t{"avx512", sad_u8, g_ssd_u8, pld_u8, g_pld_u16, g_sad_f32, g_ssd_f32};
  return t;
}

}  // namespace kernels
}  // namespace omnicam
