// The portable path: baseline x86-64 (SSE2) or any other architecture.
#include "kernels.hpp"

namespace omnicam {
namespace kernels {
namespace {
#include "kernels_generic.inc"
}  // namespace

const Table& scalar_table() {
  static const Table t{"scalar", g_sad_u8, g_ssd_u8, g_pld_u8, g_pld_u16, g_sad_f32, g_ssd_f32, nullptr, nullptr, nullptr,
                       g_columns_sad_u8, g_off_route_pld_u8, g_sad_u16};
  return t;
}

}  // namespace kernels
}  // namespace omnicam
