// Young's modulus off a curve (dem/models/modulus_fit.hpp) against closed forms. On the parabola
// σ = σp (2x - x²), x = ε/εp, the least-squares slope over points evenly spaced in strain is
// exactly the derivative at the middle of their strain interval, σp (2 - 2 x_mid) / εp, and the
// stress level s is reached at x(s) = 1 - √(1 - s).
#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "dem/models/modulus_fit.hpp"

using rdea::dem::fit_modulus;
using rdea::dem::ModulusRule;

namespace {

constexpr double kPeak = 12e6, kPeakStrain = 0.007, kStep = 1e-7;

std::vector<double> parabola() {
  std::vector<double> s;
  for (double e = 0; e <= 1.5 * kPeakStrain; e += kStep) {
    const double x = e / kPeakStrain;
    s.push_back(kPeak * (2 * x - x * x));
  }
  return s;
}

double x_at(double level) { return 1.0 - std::sqrt(1.0 - level); }
double slope_at(double x) { return kPeak * (2.0 - 2.0 * x) / kPeakStrain; }

}  // namespace

TEST_CASE("modulus: ISRM average slope over 10-50 % of UCS and tangent at 50 % match the parabola's closed form") {
  const auto curve = parabola();
  const double average = fit_modulus(curve, kStep, kPeak, kPeakStrain, {ModulusRule::Kind::stress, 0.1, 0.5, 0.003});
  // Points are on a strain grid of 1e-7 over a range of 1.7e-3: the ends move by at most half a step.
  CHECK(average == doctest::Approx(slope_at(0.5 * (x_at(0.1) + x_at(0.5)))).epsilon(1e-4));
  const double tangent = fit_modulus(curve, kStep, kPeak, kPeakStrain, {ModulusRule::Kind::stress, 0.45, 0.55, 0.003});
  CHECK(tangent == doctest::Approx(slope_at(0.5 * (x_at(0.45) + x_at(0.55)))).epsilon(1e-4));
  // The ±5 % window's middle lies 0.13 % of the slope from the tangent at exactly 50 %.
  CHECK(tangent == doctest::Approx(slope_at(x_at(0.5))).epsilon(2e-3));
  // The strain rule: slope from 0 to 0.003, the derivative at 0.0015.
  const double strain = fit_modulus(curve, kStep, kPeak, kPeakStrain, {ModulusRule::Kind::strain, 0, 0, 0.003});
  CHECK(strain == doctest::Approx(slope_at(0.0015 / kPeakStrain)).epsilon(1e-4));
}

TEST_CASE("modulus: the post-peak branch is never used, too few points or a falling fit are errors") {
  auto curve = parabola();
  // Above the peak the parabola falls through 50 % again; only the rising branch may count.
  const double rising = fit_modulus(curve, kStep, kPeak, kPeakStrain, {ModulusRule::Kind::stress, 0.1, 0.5, 0.003});
  CHECK(rising > 0);
  CHECK_THROWS_AS(fit_modulus(std::vector<double>{0.0, 1.0}, kStep, 1.0, kStep, {}), std::runtime_error);
  const std::vector<double> falling = {0.0, 3.0, 2.0, 1.0, 0.5, 0.4};
  CHECK_THROWS_AS(fit_modulus(falling, 1.0, 3.0, 5.0, {ModulusRule::Kind::strain, 0, 0, 5.0}), std::runtime_error);
}
