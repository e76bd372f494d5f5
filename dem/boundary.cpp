#include "dem/boundary.hpp"

#include <limits>
#include <numbers>


namespace rdea::dem {

Box surface_extent(const Particles& p) {
  Box b{Vec3::Constant(std::numeric_limits<double>::infinity()), Vec3::Constant(-std::numeric_limits<double>::infinity())};
  for (std::size_t i = 0; i < p.size(); ++i) {
    b.lo = b.lo.cwiseMin(p.x[i] - Vec3::Constant(p.radius[i]));
    b.hi = b.hi.cwiseMax(p.x[i] + Vec3::Constant(p.radius[i]));
  }
  return b;
}

std::vector<double> wall_stiffness(const Particles& p, double radius_multiplier) {
  std::vector<double> k(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double R = radius_multiplier * p.radius[i];
    k[i] = p.young[i] * std::numbers::pi * R * R / p.radius[i];
  }
  return k;
}

double RigidBoundary::max_stiffness() const {
  double k_max = 0.0;
  for (double k : k_) k_max = std::max(k_max, k);
  return k_max;
}


}  // namespace rdea::dem
