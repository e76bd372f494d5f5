#pragma once

#include "fields/kernels/scale_of_fluctuation.hpp"
#include "uq/core/field.hpp"
#include "uq/core/registry.hpp"

namespace rdea::fields {

/// Markov kernel ρ(d) = exp(−2r), r = √Σ (d_k/θ_k)²; ∫exp(−2|τ|/θ) dτ = θ. Rough (not
/// differentiable at 0); not separable in 3-D (its separable cousin uses the L1 distance).
class ExponentialKernel final : public uq::CorrelationKernel {
 public:
  explicit ExponentialKernel(std::array<double, 3> theta) : theta_(theta) {}
  static uq::ComponentInfo info();

  [[nodiscard]] double correlation(double dx, double dy, double dz) const override {
    return std::exp(-2.0 * scaled_lag(theta_, dx, dy, dz));
  }
  [[nodiscard]] std::array<double, 3> theta() const override { return theta_; }
  [[nodiscard]] bool separable() const override { return false; }
  [[nodiscard]] std::string name() const override { return "exponential"; }

 private:
  std::array<double, 3> theta_;  ///< scales of fluctuation [m]
};

}  // namespace rdea::fields
