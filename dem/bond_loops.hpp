#pragma once
/// The two hot loops over the bonds (simulation.cpp, Simulation::bond_pass), compiled three times
/// on x86-64: for the baseline ISA, for AVX2 + FMA, and with the block kernel's 8 lanes in one
/// AVX-512 register; chosen once at run time (bond_loops_isa). With rotations they run the SIMD
/// block kernel (bond_block.hpp: 4 bonds per block in the baseline build, 8 with AVX2 and AVX-512)
/// and the scalar kernel for the lanes it flags; docs/accuracy-cost.md has what each step bought.
/// Both loops of a build call the same out-of-line kernels, so 1 and T threads stay bitwise equal.
/// The AVX-512 build is bitwise the AVX2 + FMA one (the same operations and FMAs per lane, tested);
/// results differ in the last bits between a CPU with FMA and one without (RDEA_DEM_NO_FMA=1 forces
/// the baseline build for cross-machine bitwise comparisons; RDEA_DEM_NO_AVX512=1 the AVX2 one).

#include <cstdint>
#include <vector>

#include "dem/bond_kernels.hpp"

namespace rdea::dem {

/// Thread ranges start at multiples of this many bonds (a multiple of every SIMD block width), so
/// every bond has the same lane with any thread count.
inline constexpr std::size_t kBondBlock = kBondPack;

/// The loops run over slots: slot s holds bond `bond[s]` (live_bonds.hpp: the intact bonds with
/// the broken ones compacted out, in ascending bond order), or bond s when `bond` is null.
struct BondLoop {
  const BondConstants* bonds;  ///< the scalar kernel's record (flagged lanes, no rotation), by bond
  const BondPack* packs;       ///< the SIMD kernel's (bonds.hpp), by slot
  BondLaw law;
  const std::uint8_t* broken;  ///< by slot
  const Vec3* x;
  const Quat* q;
  std::size_t begin, end;              ///< slot range [begin, end)
  std::vector<std::uint32_t>* candidates;  ///< slots at or past the criterion (ascending)
  const std::uint32_t* bond = nullptr;     ///< slot → bond (null: the identity)

  [[nodiscard]] std::size_t bond_of(std::size_t slot) const { return bond != nullptr ? bond[slot] : slot; }
};

/// Which build of the loops runs: the baseline ISA, AVX2 + FMA, or AVX-512 (with FMA).
enum class BondIsa : std::uint8_t { base, avx2_fma, avx512 };

/// The best build this CPU runs, less what RDEA_DEM_NO_FMA / RDEA_DEM_NO_AVX512 switch off.
BondIsa bond_loops_isa();
/// True when the loops use fused multiply-adds (the AVX2 + FMA or the AVX-512 build).
bool bond_loops_fma();

/// One thread: forces straight into the particles' f and t (bond order), breaking bonds skipped.
template <bool Rotation>
void scatter_bond_forces(const BondLoop& loop, Vec3* f, Vec3* t, BondIsa isa);
/// Threads: per-bond results (force on i, torques on i and j; indexed by bond), gathered afterwards.
template <bool Rotation>
void store_bond_forces(const BondLoop& loop, Vec3* force, Vec3* torque_i, Vec3* torque_j, BondIsa isa);

}  // namespace rdea::dem
