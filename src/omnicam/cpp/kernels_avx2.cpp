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

}  // namespace

const Table& avx2_table() {
  static const Table t{"avx2", simd_sad_u8<V256>, g_ssd_u8, simd_pld_u8<V256>, g_pld_u16, g_sad_f32, g_ssd_f32, nullptr, nullptr, nullptr};
  return t;
}

}  // namespace kernels
}  // namespace omnicam
