#pragma once
// Particles of the micropolar APIC scheme and their jittered seeding.
//
// Each particle carries Dim + NW "channels" q (the Dim velocity components, then the NW
// microrotation components: 1 in 2D, 3 in 3D) and per channel an affine vector c (the
// APIC C rows for velocity, G for microrotation): q(x) ~ q_p + c_p . (x - x_p).

#include <omp.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

namespace mpapic {

template <int Dim>
struct MicropolarLayout {
  static constexpr int rotation_components = Dim == 2 ? 1 : 3;
  static constexpr int channels = Dim + rotation_components;
};

template <int Dim>
struct Particle {
  static constexpr int channels = MicropolarLayout<Dim>::channels;
  std::array<double, Dim> x{};
  std::array<double, channels> q{};
  std::array<std::array<double, Dim>, channels> c{};
};

// Uniform doubles in [0, 1) from the raw 64-bit stream: the top 53 bits, so results do
// not depend on the standard library's distribution implementations.
class UniformStream {
 public:
  explicit UniformStream(std::uint64_t seed) : engine_(seed) {}
  double next() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  std::mt19937_64& engine() { return engine_; }
  const std::mt19937_64& engine() const { return engine_; }

 private:
  std::mt19937_64 engine_;
};

// Stable counting sort by key (key[i] < buckets, i < n): start[b] (buckets + 1 entries) is
// the first position of bucket b, and place(i, position) is called once per element, in
// parallel. Each thread counts and places a contiguous range, a bucket's ranges in thread
// order, so the positions are the serial sort's for any thread count. place(i, .) may
// overwrite key[i] (read just before). `counts`: scratch.
template <class Key, class Place>
void stable_counting_sort(std::size_t n, const Key* key, std::size_t buckets, std::vector<std::size_t>& start,
                          std::vector<std::size_t>& counts, Place&& place) {
  start.assign(buckets + 1, 0);
#pragma omp parallel if (n > 32768)
  {
    const auto threads = static_cast<std::size_t>(omp_get_num_threads());
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
#pragma omp single
    counts.assign(threads * buckets, 0);
    std::size_t* mine = counts.data() + t * buckets;
    const std::size_t begin = n * t / threads, end = n * (t + 1) / threads;
    // Keys come in runs (the particles are sorted by cell): a run's count and cursor stay in
    // a register, not in an increment of memory that waits for the one before it.
    if (begin < end) {
      std::size_t run_key = key[begin], run = 0;
      for (std::size_t i = begin; i < end; ++i) {
        const std::size_t k = key[i];
        if (k != run_key) {
          mine[run_key] += run;
          run_key = k;
          run = 0;
        }
        ++run;
      }
      mine[run_key] += run;
    }
#pragma omp barrier
#pragma omp single
    {
      std::size_t position = 0;
      for (std::size_t b = 0; b < buckets; ++b) {
        start[b] = position;
        for (std::size_t u = 0; u < threads; ++u) {
          const std::size_t c = counts[u * buckets + b];
          counts[u * buckets + b] = position;
          position += c;
        }
      }
      start[buckets] = position;
    }
    if (begin < end) {
      std::size_t run_key = key[begin], cursor = mine[run_key];
      for (std::size_t i = begin; i < end; ++i) {
        const std::size_t k = key[i];
        if (k != run_key) {
          mine[run_key] = cursor;
          run_key = k;
          cursor = mine[k];
        }
        place(i, cursor++);
      }
      mine[run_key] = cursor;
    }
  }
}

// Positions of `per_cell` jittered particles in the unit cell: stratified on a k^Dim
// lattice when per_cell = k^Dim, uniform otherwise.
template <int Dim>
std::vector<std::array<double, Dim>> jittered_offsets(int per_cell, UniformStream& rng) {
  int k = 1;
  while (true) {
    int p = 1;
    for (int a = 0; a < Dim; ++a) p *= (k + 1);
    if (p > per_cell) break;
    ++k;
  }
  int lattice = 1;
  for (int a = 0; a < Dim; ++a) lattice *= k;
  std::vector<std::array<double, Dim>> out(per_cell);
  for (int s = 0; s < per_cell; ++s) {
    for (int a = 0; a < Dim; ++a) {
      if (lattice == per_cell) {
        int stratum = s;
        for (int b = 0; b < a; ++b) stratum /= k;
        stratum %= k;
        out[s][a] = (stratum + rng.next()) / k;
      } else {
        out[s][a] = rng.next();
      }
    }
  }
  return out;
}

}  // namespace mpapic
