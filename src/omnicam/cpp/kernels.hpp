// Inner kernels of the VCA, compiled once per instruction set (kernels_*.cpp)
// and chosen at run time (dispatch.cpp).  Only raw pointers cross this
// interface: the per-ISA files must not instantiate shared inline templates
// (std::vector, ...), or the linker could hand AVX code to the portable path.
#pragma once
#include <cstddef>
#include <cstdint>

namespace omnicam {
namespace kernels {

// For every shift s in [0, width), out[s] = sum over k in [0, n) of
// op(q[k], s2[s * step + k]).  q is the query in column-major order (n =
// width * height bytes), s2 the snapshot in column-major order written twice
// (2 n bytes), step = height: the snapshot shifted by s columns is then the
// contiguous run s2[s * step, s * step + n), so no shifted image is made.
using CurveU8 = void (*)(const uint8_t* q, const uint8_t* s2, size_t n, size_t step,
                         size_t width, uint64_t* out);
using CurveU16 = void (*)(const uint16_t* q, const uint16_t* s2, size_t n, size_t step,
                          size_t width, uint64_t* out);
using CurveF32 = void (*)(const float* q, const float* s2, size_t n, size_t step,
                          size_t width, double* out);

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
