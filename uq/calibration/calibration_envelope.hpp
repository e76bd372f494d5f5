#pragma once
/// Strength-envelope targets of a calibration (Target::confining_stresses): the quantities of the
/// envelope fitted to an evaluation's mean peaks, in the shape of a study summary's outputs so the
/// targets score them as any other output.

#include <vector>

#include <nlohmann/json.hpp>

namespace rdea::uq {

/// {"friction_angle": {"mean": φ [deg]}, "cohesion": {"mean": c [Pa]}, "sigma_c": {"mean": σ_c [Pa]},
/// "m_i": {"mean": m_i}} of the Mohr–Coulomb line and the intact Hoek–Brown curve through
/// (sigma3[k], peaks[k]); Hoek–Brown takes σ_ci as the peak at σ₃ = 0 when one is listed, else fits
/// it. A fit that fails (a non-frictional slope, too few confined points) leaves its quantities
/// out, and `why` says why; a NaN peak leaves every quantity out.
nlohmann::json envelope_outputs(const std::vector<double>& sigma3, const std::vector<double>& peaks, std::string& why);

}  // namespace rdea::uq
