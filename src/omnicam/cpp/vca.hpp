// The Visual Compass Algorithm (dissertation 2.4, 4.2): rotational IDF curves
// of a query against snapshots, the best shift and its IDF, threaded over
// snapshots.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace omnicam {

enum class Idf { SSD, SAD, PLD };
enum class Dtype { U8, U16, F32 };

Idf parse_idf(const std::string& name);

// An (H, W) row-major image, or n of them back to back.
struct Images {
  const void* data;
  Dtype dtype;
  size_t count, height, width;
};

// For every snapshot i of `memory` (count N, same H, W and dtype as the single
// image `query`): S[i] = the shift in [0, W) minimising
// idf(query, shift(memory[i], S[i])) (the first one on ties), D[i] its value.
// If `curves` is not null it receives the whole N x W curve.  Runs on
// `threads` threads (0: all cores); touches no Python object.  The query
// rolled by each shift is held for at most `block_bytes` worth of shifts at
// a time (memory use is bounded for large panoramas).  D is the sum over the
// pixels divided by `pixels` (0: H * W): an image with rows left out that add
// nothing at any shift (omnicam.vca.localize_matrix) keeps the full image's
// mean, bit for bit.
void localize(const Images& query, const Images& memory, Idf idf, unsigned threads,
              int64_t* S, double* D, double* curves, size_t block_bytes = size_t(16) << 20,
              size_t pixels = 0);

// Instruction-set dispatch: "scalar", "avx2", "avx512bw" (AVX-512BW without
// the bit-plane PLD), "avx512" (with it where the CPU has VPOPCNTDQ, GFNI, VBMI).
std::vector<std::string> simd_levels();  // the ones this CPU can run, best last
std::string simd_level();
void set_simd_level(const std::string& name);  // throws std::invalid_argument

}  // namespace omnicam
