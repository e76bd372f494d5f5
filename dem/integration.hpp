#pragma once
/// The step's pass over the particles (Simulation::advance): the last step's pending body forces
/// and second half kick, this step's first half kick and drift, and the rotation by ω dt. Two
/// builds of the same operations: per particle, and 4 particles per AVX2 register (x86-64 CPUs
/// with AVX2) — the same multiplications and additions in the same order, no fused multiply-add,
/// so both give the same bits (tested) and the AVX2 one is chosen wherever the CPU has it.

#include <cstddef>

#include "dem/simulation.hpp"

namespace rdea::dem {

struct ParticlePass {
  Vec3* x;
  Vec3* v;
  Vec3* w;
  Quat* q;
  Vec3* f;
  Vec3* t;
  const double* inv_mass;
  const double* inv_inertia;
  BodyForces body;  ///< applied first, when `body_on`
  double h;         ///< half step [s]
  double dt;        ///< step [s]
  bool pending;     ///< the last step's second half kick is still to be applied
  bool body_on;     ///< the pending half has gravity or damping
  bool rotation;
};

/// True when this CPU has AVX2 and RDEA_DEM_NO_AVX2 is unset (or "0").
bool particle_pass_avx2();

/// Particles [begin, end): the AVX2 build in groups of 4 (the rest, and groups whose rotation
/// leaves the small-angle series or whose |q| drifted, per particle), or per particle.
void run_particle_pass(const ParticlePass& p, std::size_t begin, std::size_t end, bool avx2);

}  // namespace rdea::dem
