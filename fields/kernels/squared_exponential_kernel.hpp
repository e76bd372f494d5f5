#pragma once

#include "fields/kernels/scale_of_fluctuation.hpp"
#include "uq/core/field.hpp"
#include "uq/core/registry.hpp"

namespace rdea::fields {

/// ρ(d) = exp(−π r²), r = √Σ (d_k/θ_k)²: the paper's kernel. ∫exp(−π τ²/θ²) dτ = θ.
/// Separable: exp(−π Σ d_k²/θ_k²) = Π exp(−π d_k²/θ_k²), so Kronecker sampling is exact.
/// The exemplary kernel: copy this file pair to add one.
class SquaredExponentialKernel final : public uq::CorrelationKernel {
 public:
  explicit SquaredExponentialKernel(std::array<double, 3> theta) : theta_(theta) {}
  static uq::ComponentInfo info();

  [[nodiscard]] double correlation(double dx, double dy, double dz) const override {
    const double r = scaled_lag(theta_, dx, dy, dz);
    return std::exp(-M_PI * r * r);
  }
  [[nodiscard]] std::array<double, 3> theta() const override { return theta_; }
  [[nodiscard]] bool separable() const override { return true; }
  [[nodiscard]] std::string name() const override { return "squared_exponential"; }

 private:
  std::array<double, 3> theta_;  ///< scales of fluctuation [m]
};

}  // namespace rdea::fields
