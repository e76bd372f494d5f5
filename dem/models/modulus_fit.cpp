#include "dem/models/modulus_fit.hpp"
#include "uq/core/diagnostics.hpp"

#include <stdexcept>
#include <string>

namespace rdea::dem {

double fit_modulus(const std::vector<double>& stress, double strain_step, double peak, double peak_strain,
                   const ModulusRule& rule) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0, m = 0;
  for (std::size_t k = 0; k < stress.size(); ++k) {
    const double x = static_cast<double>(k) * strain_step;
    const ModulusPoint use = modulus_point(rule, x, stress[k], peak, peak_strain);
    if (use == ModulusPoint::past) break;
    if (use == ModulusPoint::skip) continue;
    sx += x;
    sy += stress[k];
    sxx += x * x;
    sxy += x * stress[k];
    m += 1;
  }
  if (m < 3) {
    throw std::runtime_error(rule.kind == ModulusRule::Kind::strain
                                 ? "the sample failed before modulus_strain: too few points to fit E"
                                 : "fewer than 3 points of the curve lie in the stress range of E before the peak: "
                                   "lower strain_step or widen modulus_stress_range");
  }
  const double young = (m * sxy - sx * sy) / (m * sxx - sx * sx);
  if (!(young > 0)) {
    throw std::runtime_error("the fitted Young's modulus is not positive (" + uq::format_g(young) +
                             " Pa): the sample is not a bonded solid");
  }
  return young;
}

}  // namespace rdea::dem
