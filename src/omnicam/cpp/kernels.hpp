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

// PLD on uint8 labels over bit planes (where the CPU has the instructions;
// null otherwise).  An image of n pixels (n a multiple of 64) is n / 64
// groups of 64 pixels; each group is 8 uint64 planes, plane p holding bit p
// of the group's 64 labels (in a fixed pixel order).  Two labels differ iff
// some plane differs, so the unequal count of a group is
// popcount(OR over p of (a_p XOR b_p)).
//
// to_planes: len bytes of src (len <= groups * 64, the rest taken as zero)
// into groups * 8 uint64: plane p of group j at dst[j * group_stride + p * plane_stride].
// Returns the planes that have a set bit (bit p for plane p).
using ToPlanes = unsigned (*)(const uint8_t* src, size_t len, size_t groups, uint64_t* dst,
                          size_t group_stride, size_t plane_stride);
// query_planes: rows (1 .. 8 rolled query rows of groups * 64 bytes, back to
// back) into one shift block of q below (lanes past rows: zero planes).
// Returns the planes that have a set bit.
using QueryPlanes = unsigned (*)(const uint8_t* rows, size_t nrows, size_t groups, uint64_t* dst);
// Snapshots are compared kPlaneGroup at a time.
constexpr size_t kPlaneGroup = 8;
// q: shift blocks of 8 shifts, uint64 q[((sb * groups + j) * 8 + p) * 8 + l] =
//    plane p of group j of the query rolled by shift 8 sb + l;
// snaps: kPlaneGroup snapshots interleaved by group, snaps[(j * kPlaneGroup + g) * 8 + p].
// Both 64-byte aligned.  out[(g * sblocks + sb) * 8 + l] = unequal count of
// snapshot g against shift 8 sb + l, comparing planes 0 .. planes - 1 only:
// exact when every higher plane is zero in the query and all kPlaneGroup
// snapshots (labels below 2^planes), since equal planes add nothing.
using PldPlanes = void (*)(const uint64_t* q, const uint64_t* snaps, size_t groups, size_t sblocks,
                           unsigned planes, uint64_t* out);

// Column IDF sums of one off-route sub-image pair (off_route.hpp):
// cur: wc columns of h pixels, column-major (column i at cur + i * h);
// snap: h rows of ws_pad pixels, row-major, ws_pad a multiple of 16 (rows
// 16-byte aligned).  out[i * ws_pad + j] = sum over rows r of
// op(cur[i * h + r], snap[r * ws_pad + j]) for j < ws_pad (op: unequal -> 1
// for PLD, |a - b| for SAD); exact integers.  (SAD only: PLD has OffRoutePldU8.)
using ColumnsU8 = void (*)(const uint8_t* cur, const uint8_t* snap, size_t h, size_t wc, size_t ws_pad,
                           uint32_t* out);

// Off-route PLD on uint8 labels, summarised per current column (off_route.cpp):
// cur: the current crop, h rows of wc labels at cur + r * cur_stride (each
// row readable to a multiple of 64 bytes past its start); snapshot column j
// of the crop is column cols[j] of snap (h rows, row stride snap_stride).
// For each current column i < wc, with count(i, j) = the rows where
// the labels differ: best[i] = the first j < ws of least count, c0[i] that
// count, c1[i] the least count over |j - best[i]| > 1.  Needs h <= 255,
// 4 <= ws <= 255; best, c0, c1 hold wc rounded up to 64 bytes; scratch
// 256 * ws bytes, 64-byte aligned.
using OffRoutePldU8 = void (*)(const uint8_t* cur, size_t cur_stride, const uint8_t* snap, size_t snap_stride,
                               const uint32_t* cols, size_t h, size_t wc, size_t ws, uint8_t* scratch,
                               uint8_t* best, uint8_t* c0, uint8_t* c1);

struct Table {
  const char* name;
  CurveU8 sad_u8, ssd_u8, pld_u8;
  CurveU16 pld_u16;
  CurveF32 sad_f32, ssd_f32;
  ToPlanes to_planes;   // null where the bit-plane PLD is not available
  QueryPlanes query_planes;
  PldPlanes pld_planes;
  ColumnsU8 columns_sad_u8;
  OffRoutePldU8 off_route_pld_u8;
  // SAD on uint16 images with every value below 32768 (omnicam.vca.exact_reduction
  // makes them from whole-number float images, e.g. Sobel's); null: use the
  // scalar table's.
  CurveU16 sad_u16 = nullptr;
  // Float SAD / SSD curves summed in float32 (8 lane sums, each over n / 8
  // terms, then added up): an estimate within a relative (n / 8 + 8) * 2^-24
  // of the exact float64 curve, used to find the shifts worth an exact sum
  // (vca.cpp, run_f32_screened); null: the exact kernels only.
  using CurveF32Estimate = void (*)(const float* q, const float* snaps, size_t n, size_t width, float* out);
  CurveF32Estimate sad_f32_estimate = nullptr, ssd_f32_estimate = nullptr;
};

const Table& scalar_table();
const Table& active_table();   // the one in use (vca.cpp: OMNICAM_SIMD, set_simd_level)
const Table& avx2_table();
const Table& avx512_table();    // AVX-512BW, plus the bit-plane PLD where the CPU has it
const Table& avx512bw_table();  // AVX-512BW only (the PLD of kernels_simd.inc)

}  // namespace kernels
}  // namespace omnicam
