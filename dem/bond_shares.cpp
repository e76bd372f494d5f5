#include "dem/bond_shares.hpp"

#include <algorithm>

namespace rdea::dem {

void BondShares::plan(const LiveBonds& live, std::size_t n, int T) {
  const std::size_t m = live.size();
  const auto tt = static_cast<std::size_t>(T);
  const BondPack* const packs = live.packs();
  const auto end_i = [&](std::size_t s) { return packs[s / kBondPack].i[s % kBondPack]; };
  const auto end_j = [&](std::size_t s) { return packs[s / kBondPack].j[s % kBondPack]; };
  // Particle bounds at the i ends of the slots t m / T: about m / T own slots per thread.
  particle_.assign(tt + 1, 0);
  particle_[tt] = static_cast<std::uint32_t>(n);
  for (std::size_t t = 1; t < tt; ++t) {
    particle_[t] = m == 0 ? particle_[t - 1] : std::max(particle_[t - 1], end_i(t * m / tt));
  }
  // A thread's own slots: those whose i end is its (slots are sorted by i).
  slot_.assign(tt + 1, m);
  slot_[0] = 0;
  for (std::size_t t = 1; t < tt; ++t) {
    std::size_t lo = slot_[t - 1], hi = m;  // first slot with i ≥ particle_[t]
    while (lo < hi) {
      const std::size_t mid = lo + (hi - lo) / 2;
      if (end_i(mid) < particle_[t]) lo = mid + 1; else hi = mid;
    }
    slot_[t] = lo;
  }
  incoming_.resize(tt);
  for (auto& in : incoming_) in.clear();
  const auto owner = [&](std::uint32_t p) {
    return static_cast<std::size_t>(std::upper_bound(particle_.begin(), particle_.end(), p) - particle_.begin()) - 1;
  };
  for (std::size_t t = 0; t + 1 < tt; ++t) {
    for (std::size_t s = slot_[t]; s < slot_[t + 1]; ++s) {
      if (end_j(s) >= particle_[t + 1]) incoming_[owner(end_j(s))].push_back(static_cast<std::uint32_t>(s));
    }
  }
  threads_ = T;
  generation_ = live.generation();
  slots_ = m;
}

std::size_t BondShares::memory_bytes() const {
  std::size_t b = particle_.capacity() * sizeof(std::uint32_t) + slot_.capacity() * sizeof(std::size_t);
  for (const auto& in : incoming_) b += in.capacity() * sizeof(std::uint32_t);
  return b;
}

}  // namespace rdea::dem
