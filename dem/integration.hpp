#pragma once
/// The step's pass over the particles (Simulation::advance): the last step's pending body forces
/// and second half kick, this step's first half kick and drift, and the rotation by ω dt. Three
/// builds of the same operations: per particle, 4 particles per AVX2 register and 8 per AVX-512
/// register (x86-64 CPUs with them) — the same multiplications and additions in the same order,
/// no fused multiply-add, so all give the same bits (tested) and the widest the CPU has is chosen.

#include <cstddef>

#include "dem/particle_pass.hpp"


namespace rdea::dem {


/// PassIsa (simulation.hpp): which build of the pass runs.

/// The widest build this CPU runs, less what RDEA_DEM_NO_AVX2 (both SIMD builds) and
/// RDEA_DEM_NO_AVX512 switch off.
PassIsa particle_pass_isa();
/// True when `isa` runs on this CPU (the per-particle build always does).
bool particle_pass_supported(PassIsa isa);

/// Particles [begin, end): the SIMD builds in groups of 4 or 8 (the rest, and groups whose
/// rotation leaves the small-angle series or whose |q| drifted, per particle), or per particle.
void run_particle_pass(const ParticlePass& p, std::size_t begin, std::size_t end, PassIsa isa);

}  // namespace rdea::dem
