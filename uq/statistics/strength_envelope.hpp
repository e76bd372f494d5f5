#pragma once
/// Strength envelopes from peak stresses at several confining stresses (a sweep's design points,
/// /sweep/envelope): Mohr–Coulomb σ₁ = σ_c + N_φ σ₃ (cohesion c, friction angle φ) and intact
/// Hoek–Brown σ₁ = σ₃ + σ_ci √(m_i σ₃/σ_ci + 1), fitted per realization (the points of one sample
/// index share its random field under common seeds, so the envelope gets a distribution) and to
/// the mean peaks with bootstrap intervals over the realizations. docs/theory.md ("Strength envelope").

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <nlohmann/json.hpp>

namespace rdea::uq {

struct MohrCoulombFit {
  double intercept = 0.0;  ///< σ_c: σ₁ at σ₃ = 0 [Pa]
  double slope = 0.0;      ///< N_φ = (1 + sin φ)/(1 − sin φ) [-]
  double cohesion = 0.0;   ///< c = σ_c / (2 √N_φ) [Pa]
  double friction_angle = 0.0;  ///< φ = asin((N_φ − 1)/(N_φ + 1)) [degrees]
  double r2 = 0.0;         ///< coefficient of determination of the line [-]
};

/// Least-squares line through (σ₃, σ₁); throws std::invalid_argument with fewer than two distinct
/// σ₃ or a slope below 1 (φ < 0: not a frictional envelope) and the slope found.
MohrCoulombFit fit_mohr_coulomb(std::span<const double> sigma3, std::span<const double> sigma1);

struct HoekBrownFit {
  double sigma_ci = 0.0;  ///< uniaxial compressive strength of the intact rock [Pa]
  double mi = 0.0;        ///< m_i [-]
};

/// (σ₁ − σ₃)² = σ_ci² + m_i σ_ci σ₃ (Hoek & Brown 1980) by least squares: with `sigma_ci` given
/// (the UCS), m_i alone over the confined points; without it, both (σ_ci² the intercept). Throws
/// std::invalid_argument when there are too few confined points or the intercept is not positive.
HoekBrownFit fit_hoek_brown(std::span<const double> sigma3, std::span<const double> sigma1,
                            std::optional<double> sigma_ci);

/// The sweep summary's "envelope" block. `peaks[k][i]` is sample i's peak at confinement
/// `sigma3[k]` (NaN where it failed or is pending); realizations with every point done enter. Per
/// realization: c, φ, σ_c, m_i, σ_ci (described: n, mean, std, percentiles, and a 95 % interval
/// of the mean). Of the mean peaks: the same fits with percentile-bootstrap intervals (`level`,
/// `resamples` draws of the realizations from `seed`).
nlohmann::json strength_envelope(const std::vector<double>& sigma3, const std::vector<std::vector<double>>& peaks,
                                 double level, std::size_t resamples, std::uint64_t seed);

}  // namespace rdea::uq
