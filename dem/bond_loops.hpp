#pragma once
/// The hot loop over the bonds (simulation.cpp, Simulation::bond_pass), compiled three times on
/// x86-64: for the baseline ISA, for AVX2 + FMA, and with the block kernel's 8 lanes in one AVX-512
/// register; chosen once at run time (bond_loops_isa). With rotations it runs the SIMD block kernel
/// (bond_block.hpp: 4 bonds per block in the baseline build, 8 with AVX2 and AVX-512) and the
/// scalar kernel for the lanes it flags; docs/accuracy-cost.md has what each step bought.
/// Threads split the particles, not the bonds (BondLoop::j_end, incoming; pair_shares.hpp): each
/// adds exactly the terms of its own particles, in ascending bond order, so 1 and T threads are
/// bitwise equal.
/// The AVX-512 build is bitwise the AVX2 + FMA one (the same operations and FMAs per lane, tested);
/// results differ in the last bits between a CPU with FMA and one without (RDEA_DEM_NO_FMA=1 forces
/// the baseline build for cross-machine bitwise comparisons; RDEA_DEM_NO_AVX512=1 the AVX2 one).

#include <cstdint>
#include <vector>

#include "dem/bond_kernels.hpp"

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

/// Which build of the loops runs: the baseline ISA, AVX2 + FMA, or AVX-512 (with FMA).
enum class BondIsa : std::uint8_t { base, avx2_fma, avx512 };

/// The best build this CPU runs, less what RDEA_DEM_NO_FMA / RDEA_DEM_NO_AVX512 switch off.
BondIsa bond_loops_isa();
/// True when the loops use fused multiply-adds (the AVX2 + FMA or the AVX-512 build).
bool bond_loops_fma();

/// Forces straight into the particles' f and t (bond order), breaking bonds skipped: first the j
/// terms of `incoming`, then the slots [begin, end) (their j terms below j_end only).
template <bool Rotation>
void scatter_bond_forces(const BondLoop& loop, Vec3* f, Vec3* t, BondIsa isa);

}  // namespace rdea::dem
