#pragma once

#include <array>

#include "uq/core/model.hpp"
#include "uq/core/registry.hpp"

namespace rdea::analytic {

/// Ishigami function y = sin x1 + a sin² x2 + b x3⁴ sin x1 (Ishigami & Homma 1990), the standard
/// test of sensitivity analysis: with xᵢ ~ U(−π, π) its Sobol' indices are known in closed form
/// (docs/theory.md). The three inputs are study parameters named in `inputs`.
class IshigamiModel final : public uq::Model {
 public:
  explicit IshigamiModel(const uq::BuildContext& context);
  static uq::ComponentInfo info();

 protected:
  void evaluate_impl(const uq::SampleInput& input, uq::Outputs& outputs) const override;

 private:
  double a_, b_;
  std::array<std::size_t, 3> index_{};  ///< positions of x1, x2, x3 among the study's parameters
};

}  // namespace rdea::analytic
