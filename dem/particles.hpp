#pragma once
/// Particle storage: one contiguous array per quantity (structure of arrays), indices never
/// pointers. All SI units.

#include <cstddef>
#include <vector>

#include "dem/types.hpp"

namespace rdea::dem {

struct Particles {
  std::vector<Vec3> x;      ///< centre position [m]
  std::vector<Vec3> v;      ///< velocity [m/s]
  std::vector<Quat> q;      ///< orientation, unit quaternion, body → world
  std::vector<Vec3> w;      ///< angular velocity, world frame [rad/s]
  std::vector<Vec3> f;      ///< total force of the current step [N]
  std::vector<Vec3> t;      ///< total torque of the current step, world frame [N·m]
  std::vector<double> radius;       ///< [m]
  std::vector<double> mass;         ///< [kg]
  std::vector<double> inv_mass;     ///< [1/kg]
  std::vector<double> inertia;      ///< moment of inertia of the solid sphere, 0.4 m r² [kg·m²]
  std::vector<double> inv_inertia;  ///< [1/(kg·m²)]
  std::vector<double> young;          ///< particle Young's modulus E [Pa]
  std::vector<double> bond_strength;  ///< bond strength c (cohesion) [Pa]
  std::vector<double> friction;       ///< friction coefficient μ [-]
  std::vector<double> alpha;          ///< material coefficient α of the random field [-]

  [[nodiscard]] std::size_t size() const { return x.size(); }

  /// Solid spheres of the given centres and radii at rest, identity orientation, density ρ
  /// [kg/m³]; material arrays set to E, c, μ with α = 1 (set_material overrides them).
  static Particles spheres(const std::vector<Vec3>& centres, const std::vector<double>& radii,
                           double density, double young, double bond_strength, double friction);

  /// Sets E = α·E_mean, c = α·c_mean, μ = α·μ_mean per particle (the paper's rule). Each
  /// factor array may be empty, meaning 1 for every particle.
  void set_material(const std::vector<double>& alpha_young, const std::vector<double>& alpha_strength,
                    const std::vector<double>& alpha_friction, double young_mean,
                    double bond_strength_mean, double friction_mean);
};

}  // namespace rdea::dem
