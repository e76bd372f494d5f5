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
#include "dem/bond_loop.hpp"

namespace rdea::dem {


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
