#pragma once
/// RBD-FAST first-order Sobol' indices from any study's samples (mc, lhs, sobol designs), the
/// way SALib's `rbd_fast.analyze` computes them: for each parameter the outputs are ordered along
/// that parameter's values, folded into one period (odd ranks up, even ranks down; Plischke 2010),
/// and the share of the spectrum's variance in its first M harmonics is the index (Tarantola et al.
/// 2006), less the bias of the other harmonics' noise (Tissot & Prieur 2012). docs/sensitivity.md.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "uq/core/registry.hpp"
#include "uq/statistics/metamodel_statistic.hpp"

namespace rdea::uq {

/// The bias-corrected first-order index of the input whose values are `x`, from the outputs `y`
/// (same length, ≥ 2M + 2), with M harmonics: S − λ/(1 − λ)·(1 − S), λ = 2M/N.
double rbd_fast_first_order(std::span<const double> x, std::span<const double> y, int harmonics);
/// The same before the bias correction (the spectral share itself).
double rbd_fast_spectral_share(std::span<const double> x, std::span<const double> y, int harmonics);

class RbdFastStatistic final : public MetamodelStatistic {
 public:
  RbdFastStatistic(std::vector<std::string> outputs, std::vector<MetamodelInput> inputs, int harmonics,
                   std::size_t bootstrap, double level, std::uint64_t seed)
      : MetamodelStatistic(std::move(outputs), std::move(inputs)), harmonics_(harmonics), bootstrap_(bootstrap),
        level_(level), seed_(seed) {}
  static ComponentInfo info();
  [[nodiscard]] std::string relation_key() const override { return "rbd_fast"; }

 private:
  [[nodiscard]] nlohmann::json fit(const Eigen::MatrixXd& u, const Eigen::VectorXd& y) const override;
  int harmonics_;
  std::size_t bootstrap_;
  double level_;
  std::uint64_t seed_;
};

}  // namespace rdea::uq
