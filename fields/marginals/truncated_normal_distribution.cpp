#include "fields/marginals/truncated_normal_distribution.hpp"

#include <algorithm>
#include <cmath>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_randist.h>

#include "uq/core/gsl_errors.hpp"

namespace rdea::fields {

uq::ComponentInfo TruncatedNormalDistribution::info() {
  uq::ComponentInfo info(uq::Kind::distribution, "truncated_normal",
                         "Normal distribution truncated to [lower, upper] (mean and std are those of the untruncated normal).");
  info.params.add("mean", uq::ParamType::number).with_unit("as the variable").with_doc("Mean of the untruncated normal.");
  info.params.add("std", uq::ParamType::number).with_unit("as the variable").above(0).with_doc("Std of the untruncated normal.");
  info.params.add("lower", uq::ParamType::number).with_unit("as the variable").optional().with_doc("Lower bound (none: -infinity).");
  info.params.add("upper", uq::ParamType::number).with_unit("as the variable").optional().with_doc("Upper bound (none: +infinity).");
  info.params.check([](const nlohmann::json& p, const std::string& path, const uq::ResolveContext&, uq::Diagnostics& d) {
    const double mu = p.at("mean").get<double>(), sd = p.at("std").get<double>();
    const double lo = p.at("lower").is_null() ? -INFINITY : p.at("lower").get<double>();
    const double hi = p.at("upper").is_null() ? INFINITY : p.at("upper").get<double>();
    if (p.at("lower").is_null() && p.at("upper").is_null()) {
      d.error(path, "give 'lower', 'upper' or both (without bounds use the 'normal' distribution)");
    } else if (!(hi > lo)) {
      d.error(uq::pointer_append(path, "upper"), "must exceed lower (" + uq::describe_value(lo) + "); got " + uq::describe_value(hi));
    } else {
      const double a = (lo - mu) / sd, b = (hi - mu) / sd;
      const double mass = a > 0 ? gsl_cdf_ugaussian_Q(a) - gsl_cdf_ugaussian_Q(b) : gsl_cdf_ugaussian_P(b) - gsl_cdf_ugaussian_P(a);
      if (!(mass > 1e-300)) {
        d.error(path, "the interval [lower, upper] holds no probability of N(mean, std^2) in double precision "
                      "(it lies more than ~37 std from the mean)");
      }
    }
  });
  return info;
}

TruncatedNormalDistribution::TruncatedNormalDistribution(double mean, double std, double lower, double upper)
    : mu_(mean), sigma_(std), alpha_((lower - mean) / std), beta_((upper - mean) / std) {
  uq::gsl_errors_return_codes();
  p_alpha_ = gsl_cdf_ugaussian_P(alpha_);
  p_beta_ = gsl_cdf_ugaussian_P(beta_);
  q_alpha_ = gsl_cdf_ugaussian_Q(alpha_);
  q_beta_ = gsl_cdf_ugaussian_Q(beta_);
}

double TruncatedNormalDistribution::quantile(double u) const {
  double z;
  if (alpha_ > 0.0) {  // interval above the mean: work with upper tails
    z = gsl_cdf_ugaussian_Qinv(q_alpha_ - u * (q_alpha_ - q_beta_));
  } else {
    z = gsl_cdf_ugaussian_Pinv(p_alpha_ + u * (p_beta_ - p_alpha_));
  }
  return mu_ + sigma_ * std::clamp(z, alpha_, beta_);
}

double TruncatedNormalDistribution::quantile_complement(double q) const {
  double z;
  if (beta_ < 0.0) {  // interval below the mean: lower tails
    z = gsl_cdf_ugaussian_Pinv(p_beta_ - q * (p_beta_ - p_alpha_));
  } else {
    z = gsl_cdf_ugaussian_Qinv(q_beta_ + q * (q_alpha_ - q_beta_));
  }
  return mu_ + sigma_ * std::clamp(z, alpha_, beta_);
}

double TruncatedNormalDistribution::cdf(double x) const {
  const double z = (x - mu_) / sigma_;
  if (z <= alpha_) return 0.0;
  if (z >= beta_) return 1.0;
  return alpha_ > 0.0 ? (q_alpha_ - gsl_cdf_ugaussian_Q(z)) / (q_alpha_ - q_beta_)
                      : (gsl_cdf_ugaussian_P(z) - p_alpha_) / (p_beta_ - p_alpha_);
}

double TruncatedNormalDistribution::mean() const {
  const double z = alpha_ > 0.0 ? q_alpha_ - q_beta_ : p_beta_ - p_alpha_;
  const double pa = std::isfinite(alpha_) ? gsl_ran_ugaussian_pdf(alpha_) : 0.0;
  const double pb = std::isfinite(beta_) ? gsl_ran_ugaussian_pdf(beta_) : 0.0;
  return mu_ + sigma_ * (pa - pb) / z;
}

double TruncatedNormalDistribution::variance() const {
  const double z = alpha_ > 0.0 ? q_alpha_ - q_beta_ : p_beta_ - p_alpha_;
  const double pa = std::isfinite(alpha_) ? gsl_ran_ugaussian_pdf(alpha_) : 0.0;
  const double pb = std::isfinite(beta_) ? gsl_ran_ugaussian_pdf(beta_) : 0.0;
  const double apa = std::isfinite(alpha_) ? alpha_ * pa : 0.0;
  const double bpb = std::isfinite(beta_) ? beta_ * pb : 0.0;
  const double m = (pa - pb) / z;
  return sigma_ * sigma_ * (1.0 + (apa - bpb) / z - m * m);
}

}  // namespace rdea::fields
