#include "uq/calibration/calibration_envelope.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include "uq/statistics/strength_envelope.hpp"

namespace rdea::uq {

using nlohmann::json;

json envelope_outputs(const std::vector<double>& sigma3, const std::vector<double>& peaks, std::string& why) {
  json out = json::object();
  why.clear();
  if (std::any_of(peaks.begin(), peaks.end(), [](double p) { return !std::isfinite(p); })) {
    why = "a confining stress's run has no mean peak";
    return out;
  }
  try {
    const MohrCoulombFit mc = fit_mohr_coulomb(sigma3, peaks);
    out["friction_angle"] = {{"mean", mc.friction_angle}};
    out["cohesion"] = {{"mean", mc.cohesion}};
    out["sigma_c"] = {{"mean", mc.intercept}};
  } catch (const std::invalid_argument& e) {
    why = std::string("Mohr-Coulomb: ") + e.what();
  }
  std::optional<double> sigma_ci;
  for (std::size_t k = 0; k < sigma3.size(); ++k) {
    if (sigma3[k] == 0.0) sigma_ci = peaks[k];
  }
  try {
    out["m_i"] = {{"mean", fit_hoek_brown(sigma3, peaks, sigma_ci).mi}};
  } catch (const std::invalid_argument& e) {
    why += (why.empty() ? "" : "; ") + std::string("Hoek-Brown: ") + e.what();
  }
  return out;
}

}  // namespace rdea::uq
