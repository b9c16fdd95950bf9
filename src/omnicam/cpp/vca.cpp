#include "vca.hpp"

#include <algorithm>
#include <cmath>
#include <atomic>
#include <cstring>
#include <cstdlib>
#include <new>
#include <stdexcept>
#include <thread>

#include "kernels.hpp"
#include "parallel.hpp"

namespace omnicam {

Idf parse_idf(const std::string& name) {
  if (name == "ssd") return Idf::SSD;
  if (name == "sad") return Idf::SAD;
  if (name == "pld") return Idf::PLD;
  throw std::invalid_argument("unknown IDF '" + name + "' (expected 'ssd', 'sad' or 'pld')");
}

namespace {

using detail::Aligned;

template <typename Work>
void for_groups(size_t groups, unsigned threads, const Work& work) {
  detail::for_ranges(groups, threads, work);
}

bool cpu_has(const std::string& level) {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_cpu_init();
  if (level == "avx2") return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt");
  if (level == "avx512" || level == "avx512bw")
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
           __builtin_cpu_supports("popcnt");
#endif
  return level == "scalar";
}

const kernels::Table* table_for(const std::string& level) {
#if defined(__x86_64__) || defined(__i386__)
  if (level == "avx512") return &kernels::avx512_table();
  if (level == "avx512bw") return &kernels::avx512bw_table();
  if (level == "avx2") return &kernels::avx2_table();
#endif
  if (level == "scalar") return &kernels::scalar_table();
  return nullptr;
}

const kernels::Table* initial_table() {
  // OMNICAM_SIMD pins a level (e.g. to compare paths); otherwise the best one.
  const char* env = std::getenv("OMNICAM_SIMD");
  if (env && *env && std::string(env) != "auto") {
    if (!cpu_has(env) || !table_for(env))
      throw std::runtime_error(std::string("OMNICAM_SIMD=") + env + " is not available on this CPU");
    return table_for(env);
  }
  return table_for(simd_levels().back());
}

std::atomic<const kernels::Table*>& current() {
  static std::atomic<const kernels::Table*> t{initial_table()};
  return t;
}

// The query rolled by every shift s: row s is np.roll(query, s, axis=1),
// flattened, zero-padded to `n` elements.  Since
// idf(query, shift(snap, s)) sums op(query[i, j], snap[i, (j + s) % W]),
// that is the sum of op(rolled_s[k], snap[k]) over the flat images: both
// operands contiguous and aligned, the snapshots read as they are.
template <typename T>
void rolled_queries(const T* query, size_t h, size_t w, size_t n, size_t first, size_t rows, T* out) {
  for (size_t r = 0; r < rows; ++r) {
    const size_t s = first + r;
    T* row = out + r * n;
    const size_t d = s % w;  // query[i, j] goes to row[i, (j + d) % w]
    for (size_t i = 0; i < h; ++i) {
      std::memcpy(row + i * w + d, query + i * w, (w - d) * sizeof(T));
      std::memcpy(row + i * w, query + i * w + (w - d), d * sizeof(T));
    }
  }
}

// Folds one snapshot's IDF curve over the shift block [s0, s0 + bw) into its
// running best (strict "<": the first best shift wins ties) and, if asked,
// into the full curves.
template <typename Acc>
void fold_block(const Acc* c, size_t bw, size_t s0, size_t w, size_t i, double scale, Acc* best, int64_t* S,
                double* curves) {
  const size_t b = size_t(std::min_element(c, c + bw) - c);
  if (s0 == 0 || c[b] < best[i]) {
    best[i] = c[b];
    S[i] = int64_t(s0 + b);
  }
  if (curves)
    for (size_t s = 0; s < bw; ++s) curves[i * w + s0 + s] = double(c[s]) * scale;
}

// The rolled query rows take W x n elements, which grows as W^2 H: shifts are
// taken in blocks of at most `block_bytes` of rows (one block for the usual
// low-resolution panoramas), keeping the running best per snapshot; strict
// "<" across blocks in shift order keeps the first best shift on ties.
template <typename T, typename Acc, typename Kernel>
void run(const Images& query, const Images& memory, Kernel kernel, double scale, unsigned threads,
         size_t block_bytes, int64_t* S, double* D, double* curves) {
  constexpr size_t G = kernels::kGroup;
  const size_t h = query.height, w = query.width, hw = h * w, count = memory.count;
  const size_t n = (hw * sizeof(T) + 63) / 64 * 64 / sizeof(T);  // padded to 64 bytes
  const size_t block = std::max<size_t>(1, std::min(w, block_bytes / (n * sizeof(T))));
  Aligned<T> q(block * n);
  const T* src = static_cast<const T*>(query.data);
  const T* mem = static_cast<const T*>(memory.data);
  const size_t groups = (count + G - 1) / G;
  std::vector<Acc> best(count);


  for (size_t s0 = 0; s0 < w; s0 += block) {
    const size_t bw = std::min(block, w - s0);
    rolled_queries(src, h, w, n, s0, bw, q.ptr);
    auto work = [&](size_t begin, size_t end) {
      Aligned<T> snaps(G * n);  // padding stays zero
      std::vector<Acc> curve(G * bw);
      for (size_t grp = begin; grp < end; ++grp) {
        const size_t first = grp * G, m = std::min(G, count - first);
        for (size_t g = 0; g < G; ++g) {
          if (g < m) std::memcpy(snaps.ptr + g * n, mem + (first + g) * hw, hw * sizeof(T));
          else std::memset(static_cast<void*>(snaps.ptr + g * n), 0, hw * sizeof(T));
        }
        kernel(q.ptr, snaps.ptr, n, bw, curve.data());
        for (size_t g = 0; g < m; ++g)
          fold_block(curve.data() + g * bw, bw, s0, w, first + g, scale, best.data(), S, curves);
      }
    };
    for_groups(groups, threads, work);
  }
  for (size_t i = 0; i < count; ++i) D[i] = double(best[i]) * scale;
}

// One exact float value of the curve: the generic kernels' arithmetic
// (kernels_generic.inc: float64 terms, 16 lane sums in a fixed order), so
// it is the number they give, bit for bit.
template <bool Square>
double exact_f32(const float* a, const float* b, size_t n) {
  double lanes[16] = {0};
  for (size_t k = 0; k < n; k += 16)
    for (size_t l = 0; l < 16; ++l) {
      const double d = double(a[k + l]) - double(b[k + l]);
      lanes[l] += Square ? d * d : (d < 0 ? -d : d);
    }
  double total = 0;
  for (double x : lanes) total += x;
  return total;
}

// Float SAD / SSD without curves: the curve estimated in float32 (twice as
// many lanes), then the exact float64 sum only at the shifts whose estimate
// is within the estimate's error bound of the least one.  All terms are
// >= 0, so est = exact * (1 + e) with |e| <= g = (n / 8 + 8) * 3 * 2^-24
// (each term rounded once or, squared, thrice; each lane sums n / 8 terms;
// 8 more additions).  A shift with est > min_est * (1 + g) / (1 - g) has
// exact > min_est / (1 - g) >= the exact value at the least estimate, so it
// is neither the best shift nor tied with it: the best exact value and its
// first shift are among the ones summed exactly (g doubled for margin).
// One shift block only (every usual panorama); run() otherwise.
template <bool Square>
bool run_f32_screened(const Images& query, const Images& memory, kernels::Table::CurveF32Estimate estimate,
                      double scale, unsigned threads, size_t block_bytes, int64_t* S, double* D) {
  constexpr size_t G = kernels::kGroup;
  const size_t h = query.height, w = query.width, hw = h * w, count = memory.count;
  const size_t n = (hw + 15) / 16 * 16;
  if (!estimate || w * n * sizeof(float) > block_bytes) return false;
  const double g = 2.0 * double(n / 8 + 8) * 3.0 * std::ldexp(1.0, -24);
  if (g >= 0.25) return false;
  const double widen = (1 + g) / (1 - g);
  Aligned<float> q(w * n);
  rolled_queries(static_cast<const float*>(query.data), h, w, n, 0, w, q.ptr);
  const float* mem = static_cast<const float*>(memory.data);
  auto work = [&](size_t begin, size_t end) {
    Aligned<float> snaps(G * n);
    std::vector<float> curve(G * w);
    for (size_t grp = begin; grp < end; ++grp) {
      const size_t first = grp * G, m = std::min(G, count - first);
      for (size_t k = 0; k < G; ++k) {
        if (k < m) std::memcpy(snaps.ptr + k * n, mem + (first + k) * hw, hw * sizeof(float));
        else std::memset(static_cast<void*>(snaps.ptr + k * n), 0, hw * sizeof(float));
      }
      estimate(q.ptr, snaps.ptr, n, w, curve.data());
      for (size_t k = 0; k < m; ++k) {
        const float* c = curve.data() + k * w;
        const double limit = double(*std::min_element(c, c + w)) * widen;
        double best = 0;
        int64_t arg = -1;
        for (size_t s = 0; s < w; ++s) {
          if (double(c[s]) > limit) continue;
          const double e = exact_f32<Square>(q.ptr + s * n, snaps.ptr + k * n, n);
          if (arg < 0 || e < best) {
            best = e;
            arg = int64_t(s);
          }
        }
        S[first + k] = arg;
        D[first + k] = best * scale;
      }
    }
  };
  for_groups((count + G - 1) / G, threads, work);
  return true;
}

constexpr size_t kPlanesFrom = 8;  // snapshots; see localize()

// PLD on uint8 labels over bit planes (kernels.hpp), where the table has it.
// Same contract as run(); shift blocks are multiples of 8 shifts (one
// vector lane per shift), snapshots taken kPlaneGroup at a time and turned
// into planes straight from `memory`.
void run_pld_planes(const Images& query, const Images& memory, const kernels::Table& t, double scale,
                    unsigned threads, size_t block_bytes, int64_t* S, double* D, double* curves) {
  constexpr size_t G = kernels::kPlaneGroup;
  const size_t h = query.height, w = query.width, hw = h * w, count = memory.count;
  const size_t n = (hw + 63) / 64 * 64, groups = n / 64;
  const size_t w8 = (w + 7) / 8 * 8;
  const size_t block = std::min(w8, std::max<size_t>(8, block_bytes / n / 8 * 8));
  Aligned<uint64_t> q(block * groups * 8, false);  // query_planes writes every shift block whole
  Aligned<uint8_t> rows(8 * n);  // padding stays zero
  const uint8_t* src = static_cast<const uint8_t*>(query.data);
  const uint8_t* mem = static_cast<const uint8_t*>(memory.data);
  const size_t ngroups = (count + G - 1) / G;
  std::vector<uint64_t> best(count);


  for (size_t s0 = 0; s0 < w; s0 += block) {
    const size_t bw = std::min(block, w - s0), sblocks = (bw + 7) / 8;
    // (query_planes zeroes the lanes past bw in the last shift block.)
    unsigned query_planes = 0;  // the planes with a set bit (the same for every shift)
    for (size_t sb = 0; sb < sblocks; ++sb) {
      const size_t nr = std::min<size_t>(8, bw - sb * 8);
      rolled_queries(src, h, w, n, s0 + sb * 8, nr, rows.ptr);
      query_planes |= t.query_planes(rows.ptr, nr, groups, q.ptr + sb * groups * 64);
    }
    auto work = [&](size_t begin, size_t end) {
      Aligned<uint64_t> snaps(G * groups * 8);
      Aligned<uint64_t> counts(G * sblocks * 8);
      for (size_t grp = begin; grp < end; ++grp) {
        const size_t first = grp * G, m = std::min(G, count - first);
        unsigned used = query_planes;
        for (size_t g = 0; g < G; ++g)
          used |= t.to_planes(mem + (first + g) * hw, g < m ? hw : 0, groups, snaps.ptr + g * 8, 8 * G, 1);
        // Planes above the highest set bit are zero everywhere: skip them.
        unsigned planes = 0;
        while (used >> planes) ++planes;
        t.pld_planes(q.ptr, snaps.ptr, groups, sblocks, planes, counts.ptr);
        for (size_t g = 0; g < m; ++g)
          fold_block(counts.ptr + g * sblocks * 8, bw, s0, w, first + g, scale, best.data(), S, curves);
      }
    };
    for_groups(ngroups, threads, work);
  }
  for (size_t i = 0; i < count; ++i) D[i] = double(best[i]) * scale;
}

}  // namespace

std::vector<std::string> simd_levels() {
  std::vector<std::string> out{"scalar"};
  // "avx512bw": the AVX-512BW kernels without the bit-plane PLD (kernels.hpp),
  // to compare and test them where "avx512" has it.
  for (const char* l : {"avx2", "avx512bw", "avx512"})
    if (cpu_has(l) && table_for(l)) out.emplace_back(l);
  return out;
}

std::string simd_level() { return current().load()->name; }

const kernels::Table& kernels::active_table() { return *current().load(); }

void set_simd_level(const std::string& name) {
  const std::string level = name == "auto" ? simd_levels().back() : name;
  if (!table_for(level)) throw std::invalid_argument("unknown SIMD level '" + name + "'");
  if (!cpu_has(level)) throw std::invalid_argument("SIMD level '" + name + "' is not supported by this CPU");
  current().store(table_for(level));
}

void localize(const Images& query, const Images& memory, Idf idf, unsigned threads, int64_t* S,
              double* D, double* curves, size_t block_bytes, size_t pixels) {
  const kernels::Table& t = *current().load();
  const double n = double(pixels ? pixels : query.height * query.width);
  const double mean = 1.0 / n, percent = 100.0 / n;
  switch (query.dtype) {
    case Dtype::U8:
      if (idf == Idf::SAD) return run<uint8_t, uint64_t>(query, memory, t.sad_u8, mean, threads, block_bytes, S, D, curves);
      if (idf == Idf::SSD) return run<uint8_t, uint64_t>(query, memory, t.ssd_u8, mean, threads, block_bytes, S, D, curves);
      // Bit planes pay a fixed cost per query (the rolled query rows turned
      // into planes) and work on 8 snapshots at a time: below 8 snapshots
      // the byte kernel is as fast or faster (measured at 144 x 36 and
      // 1440 x 400).
      if (t.pld_planes && memory.count >= kPlanesFrom)
        return run_pld_planes(query, memory, t, percent, threads, block_bytes, S, D, curves);
      return run<uint8_t, uint64_t>(query, memory, t.pld_u8, percent, threads, block_bytes, S, D, curves);
    case Dtype::U16:
      if (idf == Idf::SAD) {
        // Values below 32768 only (the AVX2 kernel's contract; omnicam.vca.exact_reduction makes such images).
        const uint16_t* px[2] = {static_cast<const uint16_t*>(query.data), static_cast<const uint16_t*>(memory.data)};
        const size_t len[2] = {query.height * query.width, memory.count * query.height * query.width};
        for (size_t i = 0; i < 2; ++i)
          if (len[i] && *std::max_element(px[i], px[i] + len[i]) > 32767)
            throw std::invalid_argument("SAD on uint16 images takes values below 32768");
        const kernels::Table& k = t.sad_u16 ? t : kernels::scalar_table();
        return run<uint16_t, uint64_t>(query, memory, k.sad_u16, mean, threads, block_bytes, S, D, curves);
      }
      if (idf != Idf::PLD) throw std::invalid_argument("uint16 images take the 'pld' IDF (labels) or 'sad'");
      return run<uint16_t, uint64_t>(query, memory, t.pld_u16, percent, threads, block_bytes, S, D, curves);
    case Dtype::F32:
      if (idf == Idf::PLD) throw std::invalid_argument("'pld' compares labels: give uint8 or uint16 images, not float");
      if (!curves && idf == Idf::SAD &&
          run_f32_screened<false>(query, memory, t.sad_f32_estimate, mean, threads, block_bytes, S, D))
        return;
      if (!curves && idf == Idf::SSD &&
          run_f32_screened<true>(query, memory, t.ssd_f32_estimate, mean, threads, block_bytes, S, D))
        return;
      if (idf == Idf::SAD) return run<float, double>(query, memory, t.sad_f32, mean, threads, block_bytes, S, D, curves);
      return run<float, double>(query, memory, t.ssd_f32, mean, threads, block_bytes, S, D, curves);
  }
}

}  // namespace omnicam
