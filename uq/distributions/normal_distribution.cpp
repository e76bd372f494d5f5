#include "uq/distributions/normal_distribution.hpp"

#include <gsl/gsl_cdf.h>

namespace rdea::uq {

ComponentInfo NormalDistribution::info() {
  ComponentInfo info(Kind::distribution, "normal", "Normal (Gaussian) distribution N(mean, std^2).");
  info.params.add("mean", ParamType::number).with_unit("as the variable").with_doc("Mean.");
  info.params.add("std", ParamType::number)
      .with_unit("as the variable")
      .above(0)
      .with_doc("Standard deviation.");
  return info;
}

double NormalDistribution::quantile(double u) const {
  return mean_ + std_ * gsl_cdf_ugaussian_Pinv(u);
}

double NormalDistribution::quantile_complement(double q) const {
  return mean_ + std_ * gsl_cdf_ugaussian_Qinv(q);
}

double NormalDistribution::cdf(double x) const { return gsl_cdf_ugaussian_P((x - mean_) / std_); }

}  // namespace rdea::uq
