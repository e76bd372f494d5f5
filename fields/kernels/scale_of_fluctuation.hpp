#pragma once
/// The scale-of-fluctuation parameters every kernel shares: `theta` (isotropic) or
/// `theta_xyz` (anisotropic, one per axis), and the scaled lag they define.

#include <array>
#include <cmath>

#include "uq/core/params.hpp"

namespace rdea::fields {

/// Adds `theta` and `theta_xyz` to a kernel's declaration, with the check that exactly one is given.
void declare_scale_of_fluctuation(uq::ParamDecl& decl);
/// θx, θy, θz from resolved parameters.
std::array<double, 3> scale_of_fluctuation(const nlohmann::json& params);

/// Lag in units of the scales of fluctuation, r = √Σ (d_k/θ_k)², so that along axis k the kernel
/// reduces to its 1-D form with θ = θ_k. An axis with θ_k = 0 is uncorrelated: any lag along it
/// gives r = ∞ (ρ = 0).
inline double scaled_lag(const std::array<double, 3>& theta, double dx, double dy, double dz) {
  const double d[3] = {dx, dy, dz};
  double r2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0.0) continue;
    if (theta[k] == 0.0) return INFINITY;
    const double s = d[k] / theta[k];
    r2 += s * s;
  }
  return std::sqrt(r2);
}

}  // namespace rdea::fields
