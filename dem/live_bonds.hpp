#pragma once
/// The bonds the force loops visit (bond_loops.hpp): BondSet's SIMD packs with the broken bonds
/// compacted out, in ascending bond order, and the bond of each slot. A broken bond in a pack
/// costs a lane of the block kernel and sends its block through the scatter's general loop; a
/// failing sample breaks a fifth of its bonds. Compacting keeps the order of the intact bonds, so
/// every particle receives its bond terms in the same order: bitwise the same sums.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "dem/bonds.hpp"
#include "dem/pair_shares.hpp"

namespace rdea::dem {

class LiveBonds {
 public:
  LiveBonds() = default;
  /// Takes the packs of `bonds` (they move here) and leaves out the bonds already broken.
  explicit LiveBonds(BondSet& bonds);

  [[nodiscard]] std::size_t size() const { return bond_.size(); }
  [[nodiscard]] const BondPack* packs() const { return packs_.data(); }
  [[nodiscard]] const std::uint8_t* broken() const { return broken_.data(); }
  [[nodiscard]] const std::uint32_t* bonds() const { return bond_.data(); }
  [[nodiscard]] std::uint32_t bond(std::size_t slot) const { return bond_[slot]; }
  /// Broken slots not yet compacted out.
  [[nodiscard]] std::size_t broken_slots() const { return n_broken_; }
  /// Counts the compactions: the slots of a bond change only when this does.
  [[nodiscard]] std::uint64_t generation() const { return generation_; }
  /// How T threads share the slots (pair_shares.hpp), n particles; only when not current already.
  void share(PairShares& shares, std::size_t n, int T) const;

  /// Marks the slot's bond broken (the loops skip it until the next compaction).
  void mark_broken(std::size_t slot);
  /// Compacts once at least 1/128 of the slots (and 8) are broken: the copy took 0.32–0.36 ms at
  /// 91,031 bonds (a quarter of a 31,400-particle step; docs/accuracy-cost.md), and the broken
  /// lanes left cost at most 1/128 of the bond phase's lanes.
  void compact_if_due();
  /// Drops every broken slot now.
  void compact();

  [[nodiscard]] std::size_t memory_bytes() const;

 private:
  std::vector<BondPack> packs_;
  std::vector<std::uint32_t> bond_;
  std::vector<std::uint8_t> broken_;
  std::size_t n_broken_ = 0;
  std::uint64_t generation_ = 0;
};

}  // namespace rdea::dem
