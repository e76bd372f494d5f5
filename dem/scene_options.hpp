#pragma once
/// What a DEM scene simulates (Simulation): rotation, contacts, damping, gravity, its boundaries,
/// threads and checks. Only what the options enable is computed.

#include <vector>
#include "dem/body_forces.hpp"
#include "dem/bonds.hpp"
#include "dem/boundary.hpp"
#include "dem/platens.hpp"
#include "dem/types.hpp"

namespace rdea::dem {

struct ContactOptions {
  bool enabled = true;         ///< contacts between unbonded (never bonded or broken) pairs
  bool friction = true;        ///< shear spring with Coulomb limit; off: normal spring only
  bool rotate_history = true;  ///< turn the stored shear force into the current tangent plane
  double skin = 0.3;           ///< Verlet skin as a fraction of the smallest radius [-]
  /// When at most this many particles broke the Verlet criterion, only their pairs are searched
  /// again (a loose particle rattling at m/s would otherwise force a full rebuild every ~100
  /// steps); 0: always rebuild. The lists stay complete either way (docs/theory.md).
  int partial_movers = 8;
  double poisson = 0.25;       ///< ν of the particles for the contact shear stiffness [-]
  BondRadius radius = BondRadius::half_distance;  ///< contact radius rule, as for bonds (L = r₁ + r₂)
  double radius_multiplier = 1.0;
  PairRule stiffness_rule = PairRule::mean;  ///< E of the contact from E₁, E₂
};

struct SceneOptions {
  bool rotation = true;  ///< integrate orientations and apply torques
  ContactOptions contacts;
  DampingOptions damping;
  Vec3 gravity = Vec3::Zero();  ///< [m/s²]
  PlatenOptions platens;
  /// Four frictionless walls normal to x and y whose speeds a protocol sets (side_walls.hpp).
  bool side_walls = false;
  /// Further boundaries a test brings (indenters, grips), built at construction in this order
  /// after the platens and the side walls (scene_boundaries).
  std::vector<BoundaryFactory> boundaries;
  int threads = 1;              ///< OpenMP threads inside the step; results are the same for any value
  /// With threads > 1: switch between them and one thread as measured step times say is faster
  /// (dem/thread_tuner.hpp: threads sharing their cores with other work can be far slower).
  bool adapt_threads = false;
  bool log_breaks = true;       ///< keep a BreakEvent per broken bond
  /// Flat joints: intact joints far from breaking take the closed-form fast path
  /// (flat_joint_block.hpp); false runs every joint's element loop (the tests' reference).
  bool flat_joint_fast_path = true;
  /// Flat joints: gone joints are compacted out of the pass's packs (flat_joint_packs.hpp); false
  /// keeps them there, skipped (the tests' reference: the same bits either way).
  bool flat_joint_compaction = true;
  int check_interval = 100;     ///< steps between checks for non-finite state (and the domain)
  /// With hi > lo: a particle whose centre leaves this box [m] faster than its elastic wave speed
  /// √(E/ρ) stops the run (NumericalFailure) at the next check — an instability; a slower one is
  /// a fragment a break shot away: it is stopped where it is, its kinetic energy booked as
  /// EnergyReport::ejected.
  Vec3 domain_lo = Vec3::Zero(), domain_hi = Vec3::Zero();
  bool profile = false;         ///< time each phase of the step (bench/dem_bench)
};

}  // namespace rdea::dem
