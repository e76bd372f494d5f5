#pragma once
/// What a bond loop runs over (bond_loops.hpp, and the block kernel of bond_block.hpp): the slots
/// of the live bonds, their constants and packs, the particles' state and the thread's share.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "dem/bond_kernels.hpp"
#include "dem/bonds.hpp"
#include "dem/types.hpp"

namespace rdea::dem {

/// The loops run over slots: slot s holds bond `bond[s]` (live_bonds.hpp: the intact bonds with
/// the broken ones compacted out, in ascending bond order), or bond s when `bond` is null.
struct BondLoop {
  const BondConstants* bonds;  ///< the scalar kernel's record (flagged lanes, no rotation), by bond
  const BondPack* packs;       ///< the SIMD kernel's (bonds.hpp), by slot
  BondLaw law;
  const std::uint8_t* broken;  ///< by slot
  const Vec3* x;
  const Quat* q;
  std::size_t begin, end;              ///< slot range [begin, end): the bonds whose i end is ours
  std::vector<std::uint32_t>* candidates;  ///< slots at or past the criterion (ascending)
  const std::uint32_t* bond = nullptr;     ///< slot → bond (null: the identity)
  /// Particles from j_end on are another thread's: their j terms are left to it. Slots are sorted
  /// by i, then j > i, so a thread that owns the particles [i of slot begin, j_end) receives every
  /// term of its own particles from its range and from `incoming`.
  std::uint32_t j_end = ~std::uint32_t{0};
  /// Slots before `begin` whose j end is ours (ascending): their j terms come first, as in bond
  /// order. Their criterion is the owner of their i end's to report.
  const std::uint32_t* incoming = nullptr;
  std::size_t n_incoming = 0;

  [[nodiscard]] std::size_t bond_of(std::size_t slot) const { return bond != nullptr ? bond[slot] : slot; }
};

}  // namespace rdea::dem
