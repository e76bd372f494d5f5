#pragma once

#include <optional>
#include <string>
#include <vector>

#include "uq/core/registry.hpp"
#include "uq/core/statistic.hpp"

namespace rdea::uq {

class FittedFamily;

/// Maximum-likelihood fits of chosen families with goodness of fit and uncertainty: for each
/// family the MLE parameters, log-likelihood, AIC, AICc and BIC, the Kolmogorov–Smirnov and
/// Anderson–Darling statistics with parametric-bootstrap p-values (the parameters are estimated, so
/// the textbook tables would be wrong: each bootstrap sample is drawn from the fit and refitted),
/// and percentile intervals of the parameters from the same refits. Families are ranked by AIC,
/// AICc and BIC; `best` is the first by `rank_by`.
class FitStatistic final : public Statistic {
 public:
  FitStatistic(std::vector<std::string> families, std::optional<std::pair<double, double>> beta_bounds,
               std::size_t bootstrap, double level, std::uint64_t seed, std::string rank_by = "aic")
      : families_(std::move(families)), beta_bounds_(beta_bounds), bootstrap_(bootstrap), level_(level), seed_(seed),
        rank_by_(std::move(rank_by)) {}
  static ComponentInfo info();

  /// {"fit": {"families": {name: {...}}, "ranking_aic", "ranking_aicc", "ranking_bic": [...],
  /// "rank_by", "best": name}}
  [[nodiscard]] nlohmann::json compute(std::span<const double> values) const override;

 private:
  /// The parametric bootstrap of fitted family `fi`: p-values and parameter intervals into `entry`.
  void bootstrap_into(nlohmann::json& entry, const FittedFamily& fitted, std::size_t fi,
                      std::span<const double> values, double ks, double ad) const;

  std::vector<std::string> families_;
  std::optional<std::pair<double, double>> beta_bounds_;
  std::size_t bootstrap_;
  double level_;
  std::uint64_t seed_;
  std::string rank_by_;  ///< "aic", "aicc" or "bic"
};

}  // namespace rdea::uq
