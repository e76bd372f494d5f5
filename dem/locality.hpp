#pragma once
/// Reordering particles along a space-filling curve so that bonded and touching particles sit
/// near each other in memory (the bond and contact loops then hit the cache).

#include <cstdint>
#include <vector>

#include "dem/packing.hpp"
#include "dem/types.hpp"

namespace rdea::dem {

/// The permutation that sorts the centres along a Morton (Z-order) curve of 2²¹ cells per axis:
/// order[k] is the old index of the particle that goes to position k.
std::vector<std::uint32_t> morton_order(const std::vector<Vec3>& centres);

/// Applies morton_order to a packing (centres, radii, bond indices re-mapped and re-sorted).
void reorder_for_locality(Packing& packing);

}  // namespace rdea::dem
