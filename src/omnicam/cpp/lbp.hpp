// Local binary patterns (Ojala et al. 2002; dissertation 4.3.1) on panoramas.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace omnicam {

enum class LbpKind { Default, RI, U2, RIU2 };

LbpKind parse_lbp_kind(const std::string& name);

// Label of every P-bit pattern for `kind` (size 2^P):
//   default: the pattern itself (eq. 4.12); ri: its smallest rotation (4.13);
//   u2: the pattern if uniform (<= 2 circular 0/1 transitions), else 2^P;
//   riu2: the number of ones if uniform, else P + 1.
std::vector<uint32_t> lbp_label_table(int points, LbpKind kind);
uint32_t lbp_max_label(int points, LbpKind kind);

// LBP labels of an (h, w) image.  Sample p sits at (row - R sin(2 pi p / P),
// col + R cos(2 pi p / P)) (offsets rounded to 5 decimals, as scikit-image
// does), bilinearly interpolated; columns wrap around (panoramas are
// circular in azimuth) and rows beyond the top or bottom take the edge row.
template <typename Out>
void lbp(const double* image, size_t h, size_t w, int points, double radius, LbpKind kind, Out* out);

}  // namespace omnicam
