#include "fields/kernels/matern_kernel.hpp"

#include <gsl/gsl_sf_bessel.h>
#include <gsl/gsl_sf_gamma.h>

#include "uq/core/gsl_errors.hpp"

namespace rdea::fields {

uq::ComponentInfo MaternKernel::info() {
  uq::ComponentInfo info(uq::Kind::kernel, "matern",
                         "Matern kernel of smoothness nu, scaled so that theta is Vanmarcke's scale of fluctuation.");
  declare_scale_of_fluctuation(info.params);
  info.params.add("nu", uq::ParamType::number)
      .with_unit("1")
      .above(0)
      .at_most(50)
      .with_default(1.5)
      .with_doc("Smoothness: 0.5 exponential, 1.5 and 2.5 once and twice differentiable, large: squared exponential.");
  return info;
}

MaternKernel::MaternKernel(std::array<double, 3> theta, double nu) : theta_(theta), nu_(nu) {
  uq::gsl_errors_return_codes();
  a_ = std::exp(gsl_sf_lngamma(nu) - gsl_sf_lngamma(nu + 0.5)) / (2.0 * std::sqrt(M_PI));
  prefactor_ = std::exp((1.0 - nu) * M_LN2 - gsl_sf_lngamma(nu));
}

double MaternKernel::correlation(double dx, double dy, double dz) const {
  const double r = scaled_lag(theta_, dx, dy, dz);
  if (r == 0.0) return 1.0;
  const double x = r / a_;
  if (x > 700.0) return 0.0;  // K_ν(x) ~ e^(−x): below the smallest double long before this
  // x^ν K_ν(x) = exp(ν ln x + ln K_ν(x)): the scaled form avoids overflow of x^ν and underflow of K_ν.
  return prefactor_ * std::exp(nu_ * std::log(x) + gsl_sf_bessel_lnKnu(nu_, x));
}

}  // namespace rdea::fields
