#include "vca.hpp"

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <stdexcept>
#include <thread>

#include "kernels.hpp"

namespace omnicam {

Idf parse_idf(const std::string& name) {
  if (name == "ssd") return Idf::SSD;
  if (name == "sad") return Idf::SAD;
  if (name == "pld") return Idf::PLD;
  throw std::invalid_argument("unknown IDF '" + name + "' (expected 'ssd', 'sad' or 'pld')");
}

namespace {

bool cpu_has(const std::string& level) {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_cpu_init();
  if (level == "avx2") return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt");
  if (level == "avx512")
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
           __builtin_cpu_supports("popcnt");
#endif
  return level == "scalar";
}

const kernels::Table* table_for(const std::string& level) {
#if defined(__x86_64__) || defined(__i386__)
  if (level == "avx512") return &kernels::avx512_table();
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

// Column-major copy (twice over) of one row-major H x W image, so that a
// shift by s columns is the contiguous run starting at s * H.
template <typename T>
void doubled_columns(const T* src, size_t h, size_t w, T* dst) {
  const size_t n = h * w;
  for (size_t i = 0; i < h; ++i)
    for (size_t j = 0; j < w; ++j) dst[j * h + i] = dst[n + j * h + i] = src[i * w + j];
}

template <typename T>
void columns(const T* src, size_t h, size_t w, T* dst) {
  for (size_t i = 0; i < h; ++i)
    for (size_t j = 0; j < w; ++j) dst[j * h + i] = src[i * w + j];
}

template <typename T, typename Acc, typename Kernel>
void run(const Images& query, const Images& memory, Kernel kernel, double scale, unsigned threads,
         int64_t* S, double* D, double* curves) {
  const size_t h = query.height, w = query.width, n = h * w, count = memory.count;
  std::vector<T> q(n);
  columns(static_cast<const T*>(query.data), h, w, q.data());
  const T* mem = static_cast<const T*>(memory.data);

  auto work = [&](size_t begin, size_t end) {
    std::vector<T> s2(2 * n);
    std::vector<Acc> curve(w);
    for (size_t i = begin; i < end; ++i) {
      doubled_columns(mem + i * n, h, w, s2.data());
      kernel(q.data(), s2.data(), n, h, w, curve.data());
      const size_t best = size_t(std::min_element(curve.begin(), curve.end()) - curve.begin());
      S[i] = int64_t(best);
      D[i] = double(curve[best]) * scale;
      if (curves)
        for (size_t s = 0; s < w; ++s) curves[i * w + s] = double(curve[s]) * scale;
    }
  };

  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = unsigned(std::min<size_t>(threads, count));
  if (threads <= 1) {
    work(0, count);
    return;
  }
  std::vector<std::thread> pool;
  const size_t per = count / threads, extra = count % threads;
  size_t begin = 0;
  for (unsigned t = 0; t < threads; ++t) {
    const size_t end = begin + per + (t < extra ? 1 : 0);
    pool.emplace_back(work, begin, end);
    begin = end;
  }
  for (auto& th : pool) th.join();
}

}  // namespace

std::vector<std::string> simd_levels() {
  std::vector<std::string> out{"scalar"};
  for (const char* l : {"avx2", "avx512"})
    if (cpu_has(l) && table_for(l)) out.emplace_back(l);
  return out;
}

std::string simd_level() { return current().load()->name; }

void set_simd_level(const std::string& name) {
  const std::string level = name == "auto" ? simd_levels().back() : name;
  if (!table_for(level)) throw std::invalid_argument("unknown SIMD level '" + name + "'");
  if (!cpu_has(level)) throw std::invalid_argument("SIMD level '" + name + "' is not supported by this CPU");
  current().store(table_for(level));
}

void localize(const Images& query, const Images& memory, Idf idf, unsigned threads, int64_t* S,
              double* D, double* curves) {
  const kernels::Table& t = *current().load();
  const double n = double(query.height * query.width);
  const double mean = 1.0 / n, percent = 100.0 / n;
  switch (query.dtype) {
    case Dtype::U8:
      if (idf == Idf::SAD) return run<uint8_t, uint64_t>(query, memory, t.sad_u8, mean, threads, S, D, curves);
      if (idf == Idf::SSD) return run<uint8_t, uint64_t>(query, memory, t.ssd_u8, mean, threads, S, D, curves);
      return run<uint8_t, uint64_t>(query, memory, t.pld_u8, percent, threads, S, D, curves);
    case Dtype::U16:
      if (idf != Idf::PLD) throw std::invalid_argument("uint16 images (labels) take only the 'pld' IDF");
      return run<uint16_t, uint64_t>(query, memory, t.pld_u16, percent, threads, S, D, curves);
    case Dtype::F32:
      if (idf == Idf::PLD) throw std::invalid_argument("'pld' compares labels: give uint8 or uint16 images, not float");
      if (idf == Idf::SAD) return run<float, double>(query, memory, t.sad_f32, mean, threads, S, D, curves);
      return run<float, double>(query, memory, t.ssd_f32, mean, threads, S, D, curves);
  }
}

}  // namespace omnicam
