#pragma once

#include <vector>

#include "uq/core/model.hpp"
#include "uq/core/registry.hpp"

namespace rdea::analytic {

/// y = a + Σ bᵢ xᵢ over named uncertain parameters xᵢ of the study. With independent xᵢ its
/// mean a + Σ bᵢ E[xᵢ] and variance Σ bᵢ² Var[xᵢ] are known in closed form (docs/theory.md),
/// which makes it the end-to-end check of the pipeline. The exemplary model to copy.
class LinearModel final : public uq::Model {
 public:
  explicit LinearModel(const uq::BuildContext& context);
  static uq::ComponentInfo info();
  static std::vector<uq::OutputSpec> output_specs();

 protected:
  void evaluate_impl(const uq::SampleInput& input, uq::Outputs& outputs) const override;

 private:
  double intercept_;                   ///< a
  std::vector<std::size_t> parameter_;  ///< index of xᵢ in the study's parameters
  std::vector<double> coefficient_;     ///< bᵢ
  double cost_s_;                       ///< emulated cost per evaluation [s]
  std::optional<double> fail_above_;    ///< y above this is reported as a failure
};

}  // namespace rdea::analytic
