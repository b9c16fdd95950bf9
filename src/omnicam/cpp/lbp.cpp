#include "lbp.hpp"

#include <cmath>
#include <stdexcept>

namespace omnicam {

LbpKind parse_lbp_kind(const std::string& name) {
  if (name == "default") return LbpKind::Default;
  if (name == "ri") return LbpKind::RI;
  if (name == "u2") return LbpKind::U2;
  if (name == "riu2") return LbpKind::RIU2;
  throw std::invalid_argument("unknown LBP kind '" + name + "' (expected default, ri, u2 or riu2)");
}

namespace {
uint32_t transitions(uint32_t pattern, int p) {
  const uint32_t mask = (p == 32) ? ~0u : ((1u << p) - 1);
  const uint32_t rotated = ((pattern >> 1) | (pattern << (p - 1))) & mask;
  return uint32_t(__builtin_popcount(pattern ^ rotated));
}
}  // namespace

std::vector<uint32_t> lbp_label_table(int p, LbpKind kind) {
  const uint32_t size = 1u << p, mask = size - 1;
  std::vector<uint32_t> t(size);
  for (uint32_t x = 0; x < size; ++x) {
    switch (kind) {
      case LbpKind::Default:
        t[x] = x;
        break;
      case LbpKind::RI: {
        uint32_t best = x, r = x;
        for (int i = 1; i < p; ++i) {
          r = ((r >> 1) | (r << (p - 1))) & mask;
          best = r < best ? r : best;
        }
        t[x] = best;
        break;
      }
      case LbpKind::U2:
        t[x] = transitions(x, p) <= 2 ? x : size;
        break;
      case LbpKind::RIU2:
        t[x] = transitions(x, p) <= 2 ? uint32_t(__builtin_popcount(x)) : uint32_t(p + 1);
        break;
    }
  }
  return t;
}

uint32_t lbp_max_label(int p, LbpKind kind) {
  switch (kind) {
    case LbpKind::U2: return 1u << p;
    case LbpKind::RIU2: return uint32_t(p + 1);
    default: return (1u << p) - 1;
  }
}

template <typename Out>
void lbp(const double* image, size_t h, size_t w, int points, double radius, LbpKind kind, Out* out) {
  const auto table = lbp_label_table(points, kind);
  const size_t P = size_t(points);
  // Per sample, per row / column: the two source indices and the fraction,
  // computed from (index + offset) exactly as scikit-image does so that the
  // interpolated values (and so ties with the centre) agree bit for bit.
  std::vector<size_t> r0(P * h), r1(P * h), c0(P * w), c1(P * w);
  std::vector<double> fr(P * h), fc(P * w);
  const double pi = 3.14159265358979323846;
  for (size_t p = 0; p < P; ++p) {
    const double a = 2 * pi * double(p) / double(points);
    const double dr = std::round(-radius * std::sin(a) * 1e5) / 1e5;
    const double dc = std::round(radius * std::cos(a) * 1e5) / 1e5;
    for (size_t i = 0; i < h; ++i) {
      const double r = double(i) + dr;
      const double lo = std::floor(r), hi = std::ceil(r);
      fr[p * h + i] = r - lo;
      auto clamp = [h](double v) { return size_t(v < 0 ? 0 : (v > double(h - 1) ? double(h - 1) : v)); };
      r0[p * h + i] = clamp(lo);
      r1[p * h + i] = clamp(hi);
    }
    for (size_t j = 0; j < w; ++j) {
      const double c = double(j) + dc;
      const double lo = std::floor(c), hi = std::ceil(c);
      fc[p * w + j] = c - lo;
      auto wrap = [w](double v) {
        const long long m = (long long)(v) % (long long)(w);
        return size_t(m < 0 ? m + (long long)(w) : m);
      };
      c0[p * w + j] = wrap(lo);
      c1[p * w + j] = wrap(hi);
    }
  }
  std::vector<uint32_t> code(w);
  for (size_t i = 0; i < h; ++i) {
    const double* centre = image + i * w;
    for (size_t j = 0; j < w; ++j) code[j] = 0;
    for (size_t p = 0; p < P; ++p) {
      const double* top = image + r0[p * h + i] * w;
      const double* bottom = image + r1[p * h + i] * w;
      const double dr = fr[p * h + i];
      const size_t* a = &c0[p * w];
      const size_t* b = &c1[p * w];
      const double* f = &fc[p * w];
      for (size_t j = 0; j < w; ++j) {
        const double dc = f[j];
        const double t = (1 - dc) * top[a[j]] + dc * top[b[j]];
        const double u = (1 - dc) * bottom[a[j]] + dc * bottom[b[j]];
        const double v = (1 - dr) * t + dr * u;
        code[j] |= uint32_t(v - centre[j] >= 0) << p;
      }
    }
    for (size_t j = 0; j < w; ++j) out[i * w + j] = Out(table[code[j]]);
  }
}

template void lbp<uint8_t>(const double*, size_t, size_t, int, double, LbpKind, uint8_t*);
template void lbp<uint16_t>(const double*, size_t, size_t, int, double, LbpKind, uint16_t*);

}  // namespace omnicam
