// Inner kernels of the VCA, compiled once per instruction set (kernels_*.cpp)
// and chosen at run time (vca.cpp).  Only raw pointers cross this
// interface: the per-ISA files must not instantiate shared inline templates
// (std::vector, ...), or the linker could hand AVX code to the portable path.
#pragma once
#include <cstddef>
#include <cstdint>

namespace omnicam {
namespace kernels {

// Snapshots are compared kGroup at a time, so that every load of the query
// feeds kGroup comparisons.
constexpr size_t kGroup = 4;

// q: the query rolled by every shift, width rows of n elements each
//    (q + s * n is np.roll(query, s, axis=1), flattened and zero-padded to n);
// snaps: kGroup snapshots, flattened and zero-padded to n elements each.
// Both 64-byte aligned, n a multiple of 64 bytes.  For each snapshot g and
// shift s: out[g * width + s] = sum over k of op(q[s * n + k], snaps[g * n + k]).
// Padding is zero on both sides and adds nothing.
using CurveU8 = void (*)(const uint8_t* q, const uint8_t* snaps, size_t n, size_t width, uint64_t* out);
using CurveU16 = void (*)(const uint16_t* q, const uint16_t* snaps, size_t n, size_t width, uint64_t* out);
using CurveF32 = void (*)(const float* q, const float* snaps, size_t n, size_t width, double* out);

struct Table {
  const char* name;
  CurveU8 sad_u8, ssd_u8, pld_u8;
  CurveU16 pld_u16;
  CurveF32 sad_f32, ssd_f32;
};

const Table& scalar_table();
const Table& avx2_table();
const Table& avx512_table();

}  // namespace kernels
}  // namespace omnicam
