#include "uq/core/distribution.hpp"

#include <gsl/gsl_cdf.h>

namespace rdea::uq {

double from_standard_normal(const Distribution& marginal, double z) {
  return z <= 0.0 ? marginal.quantile(gsl_cdf_ugaussian_P(z)) : marginal.quantile_complement(gsl_cdf_ugaussian_Q(z));
}

}  // namespace rdea::uq
