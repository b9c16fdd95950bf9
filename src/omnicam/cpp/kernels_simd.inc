// SAD and PLD kernels written once over a vector type V, included by
// kernels_avx2.cpp and kernels_avx512.cpp inside an anonymous namespace
// after defining V.  V provides: reg, kBytes, zero(), load(p) (aligned),
// sad(a, b) (vpsadbw), add64(a, b), hsum64(a), count(counter, x, y) (adds 1
// to the byte lanes that count) and unequal(compared, counted) (turns the
// counted bytes into the number of unequal bytes).
//
// Each load of the query feeds kGroup = 4 snapshots.  PLD keeps per-byte
// counters and folds them into 64-bit sums (vpsadbw against zero) before
// they can wrap at 255.

static_assert(kGroup == 4, "the kernels below are unrolled for 4 snapshots");

template <typename V>
void simd_sad_u8(const uint8_t* q, const uint8_t* snaps, size_t n, size_t width, uint64_t* out) {
  const uint8_t *b0 = snaps, *b1 = snaps + n, *b2 = snaps + 2 * n, *b3 = snaps + 3 * n;
  for (size_t s = 0; s < width; ++s) {
    const uint8_t* a = q + s * n;
    typename V::reg a0 = V::zero(), a1 = a0, a2 = a0, a3 = a0;
    for (size_t k = 0; k < n; k += V::kBytes) {
      const typename V::reg x = V::load(a + k);
      a0 = V::add64(a0, V::sad(x, V::load(b0 + k)));
      a1 = V::add64(a1, V::sad(x, V::load(b1 + k)));
      a2 = V::add64(a2, V::sad(x, V::load(b2 + k)));
      a3 = V::add64(a3, V::sad(x, V::load(b3 + k)));
    }
    out[s] = V::hsum64(a0);
    out[width + s] = V::hsum64(a1);
    out[2 * width + s] = V::hsum64(a2);
    out[3 * width + s] = V::hsum64(a3);
  }
}

template <typename V>
inline typename V::reg fold(typename V::reg total, typename V::reg& counter) {
  total = V::add64(total, V::sad(counter, V::zero()));
  counter = V::zero();
  return total;
}

template <typename V>
void simd_pld_u8(const uint8_t* q, const uint8_t* snaps, size_t n, size_t width, uint64_t* out) {
  const uint8_t *b0 = snaps, *b1 = snaps + n, *b2 = snaps + 2 * n, *b3 = snaps + 3 * n;
  for (size_t s = 0; s < width; ++s) {
    const uint8_t* a = q + s * n;
    typename V::reg c0 = V::zero(), c1 = c0, c2 = c0, c3 = c0;
    typename V::reg t0 = c0, t1 = c0, t2 = c0, t3 = c0;
    unsigned since_fold = 0;
    for (size_t k = 0; k < n; k += V::kBytes) {
      const typename V::reg x = V::load(a + k);
      c0 = V::count(c0, x, V::load(b0 + k));
      c1 = V::count(c1, x, V::load(b1 + k));
      c2 = V::count(c2, x, V::load(b2 + k));
      c3 = V::count(c3, x, V::load(b3 + k));
      if (++since_fold == 255) {
        t0 = fold<V>(t0, c0);
        t1 = fold<V>(t1, c1);
        t2 = fold<V>(t2, c2);
        t3 = fold<V>(t3, c3);
        since_fold = 0;
      }
    }
    out[s] = V::unequal(n, V::hsum64(fold<V>(t0, c0)));
    out[width + s] = V::unequal(n, V::hsum64(fold<V>(t1, c1)));
    out[2 * width + s] = V::unequal(n, V::hsum64(fold<V>(t2, c2)));
    out[3 * width + s] = V::unequal(n, V::hsum64(fold<V>(t3, c3)));
  }
}
