#include "fields/marginals/beta_distribution.hpp"

#include <algorithm>
#include <cmath>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_sf_gamma.h>

#include "uq/core/gsl_errors.hpp"

namespace rdea::fields {

namespace {
double beta_mean(double a, double b) { return a / (a + b); }
double beta_sd(double a, double b) { return std::sqrt(a * b / ((a + b) * (a + b) * (a + b + 1.0))); }
}  // namespace

double BetaDistribution::max_cov_nonnegative(double a, double b) { return beta_sd(a, b) / beta_mean(a, b); }

uq::ComponentInfo BetaDistribution::info() {
  uq::ComponentInfo info(uq::Kind::distribution, "beta",
                         "Beta(a, b) scaled to a given mean and coefficient of variation (bounds follow from them).");
  info.params.add("a", uq::ParamType::number).with_unit("1").above(0).at_most(1e4).with_doc("First shape parameter.");
  info.params.add("b", uq::ParamType::number).with_unit("1").above(0).at_most(1e4).with_doc("Second shape parameter.");
  info.params.add("mean", uq::ParamType::number).with_unit("as the variable").with_doc("Mean of the variable.");
  info.params.add("cov", uq::ParamType::number).with_unit("1").above(0).with_doc("Coefficient of variation std/|mean|.");
  info.params.add("nonnegative", uq::ParamType::boolean)
      .with_default(true)
      .with_doc("Require lower bound >= 0 (material coefficients, moduli, strengths).");
  info.params.check([](const nlohmann::json& p, const std::string& path, const uq::ResolveContext&, uq::Diagnostics& d) {
    const double a = p.at("a").get<double>(), b = p.at("b").get<double>();
    const double mean = p.at("mean").get<double>(), cov = p.at("cov").get<double>();
    if (!p.at("nonnegative").get<bool>()) return;
    if (!(mean > 0)) {
      d.error(uq::pointer_append(path, "mean"), "must be > 0 for a nonnegative Beta variable; got " + uq::describe_value(mean) +
                                                    " (set \"nonnegative\": false to allow it)");
      return;
    }
    const double max_cov = max_cov_nonnegative(a, b);
    if (cov > max_cov) {
      d.error(uq::pointer_append(path, "cov"),
              "gives a negative lower bound " + uq::describe_value(mean * (1.0 - cov / max_cov)) + "; the largest cov with a "
              "nonnegative lower bound for Beta(" + uq::describe_value(a) + ", " + uq::describe_value(b) + ") is " +
                  uq::describe_value(max_cov) + "; got " + uq::describe_value(cov));
    }
  });
  return info;
}

BetaDistribution::BetaDistribution(double a, double b, double mean, double cov)
    : a_(a), b_(b), mean_(mean), sd_(cov * std::abs(mean)) {
  uq::gsl_errors_return_codes();
  width_ = sd_ / beta_sd(a, b);
  lower_ = mean - width_ * beta_mean(a, b);
  log_beta_ = gsl_sf_lnbeta(a, b);
}

double BetaDistribution::standard_quantile(double p, bool upper_tail) const {
  if (!(p > 0.0)) return upper_tail ? 1.0 : 0.0;
  if (!(p < 1.0)) return upper_tail ? 0.0 : 1.0;
  double x = upper_tail ? gsl_cdf_beta_Qinv(p, a_, b_) : gsl_cdf_beta_Pinv(p, a_, b_);
  if (!std::isfinite(x)) {
    // GSL's Newton iteration did not converge: far in a tail. There P(B ≤ x) ≈ x^a / (a B(a, b))
    // (upper tail: the same in 1 − x with b), which is then the answer to machine precision.
    const double shape = upper_tail ? b_ : a_;
    const double t = std::exp((std::log(p) + std::log(shape) + log_beta_) / shape);
    x = upper_tail ? 1.0 - t : t;
  }
  return std::clamp(x, 0.0, 1.0);
}

double BetaDistribution::quantile(double u) const { return lower_ + width_ * standard_quantile(u, false); }

double BetaDistribution::quantile_complement(double q) const { return lower_ + width_ * standard_quantile(q, true); }

double BetaDistribution::cdf(double x) const {
  const double t = (x - lower_) / width_;
  if (t <= 0.0) return 0.0;
  if (t >= 1.0) return 1.0;
  return gsl_cdf_beta_P(t, a_, b_);
}

}  // namespace rdea::fields
