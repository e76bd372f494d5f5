#pragma once
/// How T threads share a loop over pairs (the bonds' slots, the contacts) and stay bitwise equal to
/// one thread. The pairs are sorted by i, then j > i. The threads split the particles into index
/// ranges, balanced by pairs; thread t adds exactly the terms of its own particles. A particle p of
/// thread t receives, in pair order, first the j terms of the pairs whose i end belongs to an
/// earlier thread (t's `incoming` pairs), then the terms of t's own pairs (those whose i end is
/// t's, a contiguous range). No term is added by two threads, no thread writes another's
/// particles, and every sum runs in the one-thread order. Bonds: bond_loops.hpp (an incoming
/// bond's block is computed again by its j end's thread, the same bits); contacts:
/// Simulation::contact_pass (an incoming contact is computed once, by its i end's thread, before
/// a barrier).

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace rdea::dem {

class PairShares {
 public:
  /// For T ≥ 1 threads over m pairs (end_i(k), end_j(k): pair k's particles) joining n particles;
  /// `key` tells what the plan was made for (current()).
  template <class EndI, class EndJ>
  void plan(std::size_t m, std::size_t n, int T, std::uint64_t key, EndI end_i, EndJ end_j);
  [[nodiscard]] bool current(std::uint64_t key, int T) const { return T == threads_ && key == key_; }
  /// Thread t's particles [first, end) and own pairs [pair_begin, pair_end).
  [[nodiscard]] std::uint32_t first(int t) const { return particle_[static_cast<std::size_t>(t)]; }
  [[nodiscard]] std::uint32_t end(int t) const { return particle_[static_cast<std::size_t>(t) + 1]; }
  [[nodiscard]] std::size_t pair_begin(int t) const { return pair_[static_cast<std::size_t>(t)]; }
  [[nodiscard]] std::size_t pair_end(int t) const { return pair_[static_cast<std::size_t>(t) + 1]; }
  /// Pairs before pair_begin(t) whose j end is t's, ascending.
  [[nodiscard]] const std::vector<std::uint32_t>& incoming(int t) const {
    return incoming_[static_cast<std::size_t>(t)];
  }
  [[nodiscard]] std::size_t memory_bytes() const;

 private:
  int threads_ = 0;
  std::uint64_t key_ = ~std::uint64_t{0};
  std::vector<std::uint32_t> particle_;  // T + 1 bounds
  std::vector<std::size_t> pair_;        // T + 1 bounds
  std::vector<std::vector<std::uint32_t>> incoming_;
};

template <class EndI, class EndJ>
void PairShares::plan(std::size_t m, std::size_t n, int T, std::uint64_t key, EndI end_i, EndJ end_j) {
  const auto tt = static_cast<std::size_t>(T);
  // Particle bounds at the i ends of the pairs t m / T: about m / T own pairs per thread.
  particle_.assign(tt + 1, 0);
  particle_[tt] = static_cast<std::uint32_t>(n);
  for (std::size_t t = 1; t < tt; ++t) {
    particle_[t] = m == 0 ? particle_[t - 1] : std::max(particle_[t - 1], end_i(t * m / tt));
  }
  // A thread's own pairs: those whose i end is its (the pairs are sorted by i).
  pair_.assign(tt + 1, m);
  pair_[0] = 0;
  for (std::size_t t = 1; t < tt; ++t) {
    std::size_t lo = pair_[t - 1], hi = m;  // the first pair with i ≥ particle_[t]
    while (lo < hi) {
      const std::size_t mid = lo + (hi - lo) / 2;
      if (end_i(mid) < particle_[t]) lo = mid + 1; else hi = mid;
    }
    pair_[t] = lo;
  }
  incoming_.resize(tt);
  for (auto& in : incoming_) in.clear();
  for (std::size_t t = 0; t + 1 < tt; ++t) {
    for (std::size_t k = pair_[t]; k < pair_[t + 1]; ++k) {
      const std::uint32_t j = end_j(k);
      if (j < particle_[t + 1]) continue;
      const auto owner = std::upper_bound(particle_.begin(), particle_.end(), j) - particle_.begin() - 1;
      incoming_[static_cast<std::size_t>(owner)].push_back(static_cast<std::uint32_t>(k));
    }
  }
  threads_ = T;
  key_ = key;
}

}  // namespace rdea::dem
