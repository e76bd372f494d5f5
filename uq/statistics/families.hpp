#pragma once
/// Maximum-likelihood fits of the distribution families a user compares UCS or E against
/// (docs/theory.md): normal, lognormal, Weibull, gamma, Gumbel (maxima) and 4-parameter Beta.

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rdea::uq {

/// One fitted distribution: its parameters, and the functions the goodness-of-fit tests need.
class FittedFamily {
 public:
  virtual ~FittedFamily() = default;
  [[nodiscard]] virtual std::string family() const = 0;
  [[nodiscard]] virtual nlohmann::json parameters() const = 0;
  [[nodiscard]] virtual std::size_t parameter_count() const = 0;
  [[nodiscard]] virtual double cdf(double x) const = 0;
  [[nodiscard]] virtual double quantile(double u) const = 0;
  [[nodiscard]] virtual double log_pdf(double x) const = 0;
  [[nodiscard]] double log_likelihood(std::span<const double> x) const;
};

/// The families `fit` knows, in this order: normal, lognormal, weibull, gamma, gumbel, beta.
const std::vector<std::string>& fit_families();

/// A fitted 4-parameter Beta shape above this is refused as the family's normal or gamma limit:
/// its likelihood there has no maximum, and such a Beta is indistinguishable from the limit.
inline constexpr double kBetaShapeLimit = 1e3;

/// MLE of `family` to `x` (n ≥ 3). Returns nullptr with `why` set when the family cannot describe
/// the data (e.g. lognormal for non-positive values) or the likelihood has no maximum.
/// `beta_bounds`: known [lower, upper] for the Beta family (then a 2-parameter fit), else all four.
std::unique_ptr<FittedFamily> fit_family(const std::string& family, std::span<const double> x,
                                         const std::optional<std::pair<double, double>>& beta_bounds, std::string& why);

/// Kolmogorov–Smirnov D = sup |F_n − F| and Anderson–Darling A² of sorted data against F.
double ks_statistic(std::span<const double> sorted, const FittedFamily& f);
double ad_statistic(std::span<const double> sorted, const FittedFamily& f);

}  // namespace rdea::uq
