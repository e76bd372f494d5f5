#pragma once

#include "fields/kernels/scale_of_fluctuation.hpp"
#include "uq/core/field.hpp"
#include "uq/core/registry.hpp"

namespace rdea::fields {

/// Matérn kernel of smoothness ν: ρ(r) = 2^(1−ν)/Γ(ν) (r/a)^ν K_ν(r/a) in the scaled lag r, with
/// a = Γ(ν) / (2√π Γ(ν + ½)) so that ∫ρ dτ = θ along each axis (docs/theory.md). ν = ½ is the
/// exponential kernel; ν → ∞ tends to the squared exponential.
class MaternKernel final : public uq::CorrelationKernel {
 public:
  MaternKernel(std::array<double, 3> theta, double nu);
  static uq::ComponentInfo info();

  [[nodiscard]] double correlation(double dx, double dy, double dz) const override;
  [[nodiscard]] std::array<double, 3> theta() const override { return theta_; }
  [[nodiscard]] bool separable() const override { return false; }
  [[nodiscard]] std::string name() const override { return "matern"; }

 private:
  std::array<double, 3> theta_;  ///< scales of fluctuation [m]
  double nu_;                    ///< smoothness
  double a_;                     ///< length in units of θ
  double prefactor_;             ///< 2^(1−ν)/Γ(ν)
};

}  // namespace rdea::fields
