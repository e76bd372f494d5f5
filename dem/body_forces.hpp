#pragma once
/// Forces of a particle on itself: damping (viscous or Cundall's local) and gravity, applied in the
/// particle pass (integration.hpp) once every other force is in. docs/theory.md ("Damping").

#include <cstddef>
#include <cstdint>
#include <Eigen/Core>
#include "dem/types.hpp"

namespace rdea::dem {

enum class DampingType {
  none,
  viscous,  ///< F = −ν m v, M = −ν I ω (ESyS LinDamping/RotDamping, absolute velocity) — ν in 1/s
  local,    ///< F_k = −λ |F_k| sign(v_k) per component (Cundall's non-viscous local damping) — λ in [0, 1)
};

struct DampingOptions {
  DampingType type = DampingType::none;
  double coefficient = 0.0;  ///< ν [1/s] for viscous, λ [-] for local
};

/// Gravity and viscous or local damping of one particle, which need nothing but that particle:
/// the step applies them inside its second kick, compute_forces in a loop of their own.
/// Which build of the particle pass runs (integration.hpp): per particle, 4 particles per AVX2
/// register, or 8 per AVX-512 register (integration_simd.hpp: the same operations in the same
/// order in all three).
enum class PassIsa : std::uint8_t { scalar, avx2, avx512 };

struct BodyForces {
  Vec3* f;
  Vec3* t;
  const Vec3* v;  ///< half-step velocities: the damping's work over the step is F_d·v dt
  const Vec3* w;
  const double* mass;
  const double* inertia;
  double* damping_work;
  Vec3 gravity;
  double nu;  ///< damping coefficient
  double dt;
  DampingType damping;
  bool rotation;
  bool has_gravity;

  /// Adds them to particle i, once every other force on it is in f[i] (local damping opposes it).
  [[gnu::always_inline]] inline void apply(std::size_t i) const {
    if (has_gravity) f[i] += mass[i] * gravity;
    if (damping == DampingType::viscous) {
      const Vec3 fd = (-nu * mass[i]) * v[i];
      f[i] += fd;
      double work = -fd.dot(v[i]);
      if (rotation) {
        const Vec3 td = (-nu * inertia[i]) * w[i];
        t[i] += td;
        work -= td.dot(w[i]);
      }
      damping_work[i] += work * dt;
    } else if (damping == DampingType::local) {
      // sign(v) from two comparisons as masks (Eigen arrays, no branch): the signs of a resting
      // sample's velocities are random, and branches on them doubled the step's integration
      // (docs/accuracy-cost.md "Damping"). Same values as a sign function with sign(0) = 0.
      const auto damp = [this](const Vec3& load, const Vec3& velocity, double& work) {
        const Eigen::Array3d l = load.array(), u = velocity.array();
        const Eigen::Array3d sg = (u > 0.0).cast<double>() - (u < 0.0).cast<double>();
        const Eigen::Array3d d = (-nu) * l.abs() * sg;
        work -= (d * u).sum();
        return Vec3((l + d).matrix());
      };
      double work = 0.0;
      f[i] = damp(f[i], v[i], work);
      if (rotation) t[i] = damp(t[i], w[i], work);
      damping_work[i] += work * dt;
    }
  }
};

}  // namespace rdea::dem
