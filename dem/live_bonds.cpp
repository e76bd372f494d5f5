#include "dem/live_bonds.hpp"

#include <algorithm>

namespace rdea::dem {

LiveBonds::LiveBonds(BondSet& bonds) : packs_(std::move(bonds.packs)), bond_(bonds.size()), broken_(bonds.broken) {
  bonds.packs.clear();
  for (std::size_t k = 0; k < bond_.size(); ++k) bond_[k] = static_cast<std::uint32_t>(k);
  n_broken_ = static_cast<std::size_t>(
      std::count_if(broken_.begin(), broken_.end(), [](std::uint8_t b) { return b != 0U; }));
  if (n_broken_ > 0) compact();
}

void LiveBonds::mark_broken(std::size_t slot) {
  if (broken_[slot] != 0U) return;
  broken_[slot] = 1;
  ++n_broken_;
}

void LiveBonds::compact_if_due() {
  if (n_broken_ >= 8 && n_broken_ * 128 >= size()) compact();
}

void LiveBonds::compact() {
  ++generation_;
  // In place: a slot only moves down, after it has been read.
  std::size_t w = 0;
  for (std::size_t s = 0; s < size(); ++s) {
    if (broken_[s] != 0U) continue;
    if (w != s) {
      copy_bond_lane(packs_[s / kBondPack], s % kBondPack, packs_[w / kBondPack], w % kBondPack);
      bond_[w] = bond_[s];
    }
    ++w;
  }
  bond_.resize(w);
  broken_.assign(w, 0);
  n_broken_ = 0;
  packs_.resize((w + kBondPack - 1) / kBondPack);
  // The last pack's lanes past the last bond repeat it (computed and ignored, as in make_bonds).
  if (w % kBondPack != 0) {
    BondPack& last = packs_.back();
    for (std::size_t b = w % kBondPack; b < kBondPack; ++b) copy_bond_lane(last, (w - 1) % kBondPack, last, b);
  }
}

void LiveBonds::share(PairShares& shares, std::size_t n, int T) const {
  if (shares.current(generation_, T)) return;
  const BondPack* const p = packs_.data();
  shares.plan(size(), n, T, generation_, [p](std::size_t s) { return p[s / kBondPack].i[s % kBondPack]; },
              [p](std::size_t s) { return p[s / kBondPack].j[s % kBondPack]; });
}

std::size_t LiveBonds::memory_bytes() const {
  return packs_.capacity() * sizeof(BondPack) + bond_.capacity() * sizeof(std::uint32_t) +
         broken_.capacity() * sizeof(std::uint8_t);
}

}  // namespace rdea::dem
