#pragma once
/// The force a specimen transmits across a plane: what Cauchy's traction is in a particle
/// assembly. Every intact bond and touching contact whose centre line crosses the plane carries
/// its force from one side to the other, so Σ f / area is the mean stress across the plane's
/// patch, with no volume or porosity to choose (docs/theory.md "Brazilian test").

#include "dem/simulation.hpp"

namespace rdea::dem {

/// A patch of the plane x[normal] = at: the pairs whose centre line crosses it where
/// x[band_axis] lies in [lo, hi].
struct PlanePatch {
  int normal = 0;     ///< axis normal to the plane (0 x, 1 y, 2 z)
  double at = 0.0;    ///< the plane's position on that axis [m]
  int band_axis = 2;  ///< axis the patch is bounded along
  double lo = 0.0, hi = 0.0;  ///< the patch's extent along band_axis [m]
};

/// The force the particles on the + side of the plane exert on those on the − side through the
/// patch, at the particles' current state (the bond law and the contacts' overlap and stored shear
/// force) [N]. Its normal component / the patch's area is the normal
/// stress across it, tension positive.
Vec3 force_across(const Simulation& sim, const PlanePatch& patch);

}  // namespace rdea::dem
