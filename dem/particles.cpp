#include "dem/particles.hpp"
#include "uq/core/diagnostics.hpp"

#include <numbers>
#include <stdexcept>
#include <string>

namespace rdea::dem {

Particles Particles::spheres(const std::vector<Vec3>& centres, const std::vector<double>& radii,
                             double density, double young, double bond_strength, double friction) {
  if (centres.size() != radii.size()) {
    throw std::invalid_argument("Particles::spheres: " + std::to_string(centres.size()) + " centres but " +
                                std::to_string(radii.size()) + " radii");
  }
  if (!(density > 0.0)) throw std::invalid_argument("Particles::spheres: density must be > 0");
  const std::size_t n = centres.size();
  Particles p;
  p.x = centres;
  p.v.assign(n, Vec3::Zero());
  p.q.assign(n, Quat::Identity());
  p.w.assign(n, Vec3::Zero());
  p.f.assign(n, Vec3::Zero());
  p.t.assign(n, Vec3::Zero());
  p.radius = radii;
  p.mass.resize(n);
  p.inv_mass.resize(n);
  p.inertia.resize(n);
  p.inv_inertia.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = radii[i];
    if (!(r > 0.0) || !std::isfinite(r)) {
      throw std::invalid_argument("Particles::spheres: particle " + std::to_string(i) +
                                  " has radius " + uq::format_g(r) + "; must be finite and > 0");
    }
    p.mass[i] = density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    p.inv_mass[i] = 1.0 / p.mass[i];
    p.inertia[i] = 0.4 * p.mass[i] * r * r;
    p.inv_inertia[i] = 1.0 / p.inertia[i];
  }
  p.young.assign(n, young);
  p.bond_strength.assign(n, bond_strength);
  p.friction.assign(n, friction);
  p.alpha.assign(n, 1.0);
  return p;
}

void Particles::set_material(const std::vector<double>& alpha_young,
                             const std::vector<double>& alpha_strength,
                             const std::vector<double>& alpha_friction, double young_mean,
                             double bond_strength_mean, double friction_mean) {
  const std::size_t n = size();
  const auto check = [n](const std::vector<double>& a, const char* what) {
    if (!a.empty() && a.size() != n) {
      throw std::invalid_argument(std::string("Particles::set_material: ") + what + " has " +
                                  std::to_string(a.size()) + " values for " + std::to_string(n) +
                                  " particles");
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (!(a[i] > 0.0) || !std::isfinite(a[i])) {
        throw std::invalid_argument(std::string("Particles::set_material: ") + what + " of particle " +
                                    std::to_string(i) + " is " + std::to_string(a[i]) +
                                    "; material coefficients must be finite and > 0");
      }
    }
  };
  check(alpha_young, "the Young's modulus coefficient");
  check(alpha_strength, "the bond strength coefficient");
  check(alpha_friction, "the friction coefficient factor");
  for (std::size_t i = 0; i < n; ++i) {
    const double ae = alpha_young.empty() ? 1.0 : alpha_young[i];
    young[i] = ae * young_mean;
    bond_strength[i] = (alpha_strength.empty() ? 1.0 : alpha_strength[i]) * bond_strength_mean;
    friction[i] = (alpha_friction.empty() ? 1.0 : alpha_friction[i]) * friction_mean;
    alpha[i] = ae;
  }
}

}  // namespace rdea::dem
