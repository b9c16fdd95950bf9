// AVX-512BW kernels: 64 aligned bytes per step (kernels_simd.inc).  PLD
// counts unequal bytes: vpcmpneqb into a mask, a masked add of 1.
// Compiled with -mavx512f -mavx512bw (CMakeLists.txt); called only when the
// CPU reports both.
#include <immintrin.h>

#include "kernels.hpp"

namespace omnicam {
namespace kernels {
namespace {
#include "kernels_generic.inc"

struct V512 {
  using reg = __m512i;
  static constexpr size_t kBytes = 64;
  static reg zero() { return _mm512_setzero_si512(); }
  static reg load(const uint8_t* p) { return _mm512_load_si512(p); }
  static reg sad(reg a, reg b) { return _mm512_sad_epu8(a, b); }
  static reg add64(reg a, reg b) { return _mm512_add_epi64(a, b); }
  static uint64_t hsum64(reg a) { return uint64_t(_mm512_reduce_add_epi64(a)); }
  static reg count(reg counter, reg x, reg y) {
    return _mm512_mask_add_epi8(counter, _mm512_cmpneq_epi8_mask(x, y), counter, _mm512_set1_epi8(1));
  }
  static uint64_t unequal(size_t, uint64_t counted) { return counted; }
};

#include "kernels_simd.inc"

}  // namespace

const Table& avx512_table() {
  static const Table t{"avx512", simd_sad_u8<V512>, g_ssd_u8, simd_pld_u8<V512>, g_pld_u16, g_sad_f32, g_ssd_f32};
  return t;
}

}  // namespace kernels
}  // namespace omnicam
