#include "uq/distributions/lognormal_distribution.hpp"

#include <cmath>

#include <gsl/gsl_cdf.h>

namespace rdea::uq {

LognormalDistribution::LognormalDistribution(double mean, double cov)
    : mean_(mean), cov_(cov), sigma_(std::sqrt(std::log1p(cov * cov))) {
  mu_ = std::log(mean) - 0.5 * sigma_ * sigma_;
}

ComponentInfo LognormalDistribution::info() {
  ComponentInfo info(Kind::distribution, "lognormal",
                     "Lognormal distribution given by its mean and coefficient of variation.");
  info.params.add("mean", ParamType::number)
      .with_unit("as the variable")
      .above(0)
      .with_doc("Mean of the variable (not of its logarithm).");
  info.params.add("cov", ParamType::number)
      .with_unit("1")
      .above(0)
      .with_doc("Coefficient of variation std/mean.");
  return info;
}

double LognormalDistribution::quantile(double u) const {
  return std::exp(mu_ + sigma_ * gsl_cdf_ugaussian_Pinv(u));
}

double LognormalDistribution::quantile_complement(double q) const {
  return std::exp(mu_ + sigma_ * gsl_cdf_ugaussian_Qinv(q));
}

double LognormalDistribution::cdf(double x) const {
  return x <= 0.0 ? 0.0 : gsl_cdf_ugaussian_P((std::log(x) - mu_) / sigma_);
}

}  // namespace rdea::uq
