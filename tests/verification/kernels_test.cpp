#include <doctest/doctest.h>

#include <cmath>

#include "tests/field_support.hpp"

using rdea::test::kernel;
using nlohmann::json;

namespace {
/// ∫ ρ along axis `axis` over [−L, L] by the composite Simpson rule (ρ decays well within L).
double axis_integral(const rdea::uq::CorrelationKernel& k, int axis, double length) {
  const int n = 200000;  // even
  const double h = 2.0 * length / n;
  double sum = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double t = -length + i * h;
    const double rho = k.correlation(axis == 0 ? t : 0.0, axis == 1 ? t : 0.0, axis == 2 ? t : 0.0);
    sum += rho * (i == 0 || i == n ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0));
  }
  return sum * h / 3.0;
}
}  // namespace

TEST_CASE("kernels: Vanmarcke's scale of fluctuation is the integral of rho along each axis") {
  // The exponential kernel's integral over [−40θ, 40θ] misses 2·e^(−80)·θ/2: negligible.
  const json kernels[] = {
      {{"type", "squared_exponential"}, {"theta_xyz", {0.01, 0.02, 0.005}}},
      {{"type", "exponential"}, {"theta_xyz", {0.01, 0.02, 0.005}}},
      {{"type", "matern"}, {"nu", 0.5}, {"theta_xyz", {0.01, 0.02, 0.005}}},
      {{"type", "matern"}, {"nu", 1.5}, {"theta_xyz", {0.01, 0.02, 0.005}}},
      {{"type", "matern"}, {"nu", 2.5}, {"theta_xyz", {0.01, 0.02, 0.005}}},
      {{"type", "matern"}, {"nu", 7.0}, {"theta_xyz", {0.01, 0.02, 0.005}}},
  };
  const double theta[3] = {0.01, 0.02, 0.005};
  for (const auto& spec : kernels) {
    CAPTURE(spec.dump());
    const auto k = kernel(spec);
    for (int axis = 0; axis < 3; ++axis) {
      CHECK(axis_integral(*k, axis, 40 * theta[axis]) == doctest::Approx(theta[axis]).epsilon(1e-6));
    }
    CHECK(k->correlation(0, 0, 0) == 1.0);
  }
}

TEST_CASE("kernels: closed forms and conventions of other codes") {
  const auto se = kernel({{"type", "squared_exponential"}, {"theta", 0.01}});
  // ρ(θ/2) = exp(−π/4); GSTools' Gaussian model with length ℓ = θ/2: exp(−(π/4)(r/ℓ)²);
  // the machine-learning RBF exp(−r²/(2l²)) with l = θ/√(2π).
  const double r = 0.0037;
  CHECK(se->correlation(0.005, 0, 0) == doctest::Approx(std::exp(-M_PI / 4)).epsilon(1e-14));
  CHECK(se->correlation(r, 0, 0) == doctest::Approx(std::exp(-(M_PI / 4) * std::pow(r / 0.005, 2))).epsilon(1e-14));
  const double l = 0.01 / std::sqrt(2 * M_PI);
  CHECK(se->correlation(0, r, 0) == doctest::Approx(std::exp(-r * r / (2 * l * l))).epsilon(1e-14));
  CHECK(se->separable());
  // Separable: ρ(dx, dy, dz) = ρ(dx) ρ(dy) ρ(dz).
  CHECK(se->correlation(0.003, 0.004, 0.002) ==
        doctest::Approx(se->correlation(0.003, 0, 0) * se->correlation(0, 0.004, 0) * se->correlation(0, 0, 0.002)).epsilon(1e-14));
  const auto ex = kernel({{"type", "exponential"}, {"theta", 0.01}});
  CHECK(ex->correlation(0.003, 0.004, 0) == doctest::Approx(std::exp(-2 * 0.005 / 0.01)).epsilon(1e-14));
  // Matérn ν = 1/2 is the exponential kernel; ν = 3/2 is (1 + x) e^(−x) with x = r/a, a = θ/4 (θ = 4a).
  const auto m05 = kernel({{"type", "matern"}, {"nu", 0.5}, {"theta", 0.01}});
  const auto m15 = kernel({{"type", "matern"}, {"nu", 1.5}, {"theta", 0.01}});
  for (const double d : {0.0001, 0.002, 0.01, 0.05}) {
    CHECK(m05->correlation(d, 0, 0) == doctest::Approx(ex->correlation(d, 0, 0)).epsilon(1e-12));
    const double x = d / (0.01 / 4.0);
    CHECK(m15->correlation(0, 0, d) == doctest::Approx((1 + x) * std::exp(-x)).epsilon(1e-12));
  }
  CHECK(m15->correlation(10.0, 0, 0) == 0.0);  // far tail underflows cleanly, no NaN
}

TEST_CASE("kernels: anisotropy reduces to the 1-D kernel with theta_k along axis k — theta = 0 is white noise") {
  const auto k = kernel({{"type", "squared_exponential"}, {"theta_xyz", {0.04, 0.04, 0.01}}});
  CHECK(k->correlation(0.01, 0, 0) == doctest::Approx(std::exp(-M_PI / 16)).epsilon(1e-14));
  CHECK(k->correlation(0, 0, 0.01) == doctest::Approx(std::exp(-M_PI)).epsilon(1e-14));
  const auto white = kernel({{"type", "exponential"}, {"theta", 0.0}});
  CHECK(white->white());
  CHECK(white->correlation(1e-9, 0, 0) == 0.0);
  CHECK(white->correlation(0, 0, 0) == 1.0);
  const auto layered = kernel({{"type", "exponential"}, {"theta_xyz", {0.05, 0.05, 0.0}}});
  CHECK_FALSE(layered->white());
  CHECK(layered->correlation(0.01, 0, 0) > 0.0);
  CHECK(layered->correlation(0, 0, 1e-6) == 0.0);  // uncorrelated between layers
}
