#include <doctest/doctest.h>

#include <cmath>

#include "tests/field_support.hpp"
#include "uq/core/diagnostics.hpp"

using namespace rdea;
using nlohmann::json;

// Two independent checks per generator:
//  (1) accuracy: the covariance it implies at the points (computed exactly, no sampling) against
//      the kernel, within the error documented in docs/theory.md;
//  (2) consistency: many realizations have mean 0 and the implied covariance within sampling error,
//      so generate() does what implied_covariance() says.
// Points: a 6 × 6 × 6 lattice at spacing 0.35 θ, jittered by ±0.1 θ (216 points, 23,436 entries).

namespace {

const json kSquaredExponential = {{"type", "squared_exponential"}, {"theta", 1.0}};
const json kExponential = {{"type", "exponential"}, {"theta", 1.0}};
const json kMatern = {{"type", "matern"}, {"nu", 1.5}, {"theta", 1.0}};
const json kAnisotropic = {{"type", "squared_exponential"}, {"theta_xyz", {2.0, 1.0, 0.5}}};

const std::vector<uq::Point3>& points() {
  static const auto p = test::jittered_points(6, 6, 6, 0.35);
  return p;
}

struct Prepared {
  std::unique_ptr<uq::CorrelationKernel> kernel;
  std::unique_ptr<uq::FieldGenerator> generator;
  Eigen::MatrixXd implied, exact;
};

Prepared prepare(const json& gen_spec, const json& kernel_spec) {
  Prepared p;
  p.kernel = test::kernel(kernel_spec);
  p.generator = test::generator(gen_spec);
  uq::FieldReport report;
  p.generator->prepare(points(), *p.kernel, report);
  const auto n = static_cast<Eigen::Index>(points().size());
  const auto c = p.generator->implied_covariance();
  REQUIRE(c.size() == static_cast<std::size_t>(n * n));
  p.implied = Eigen::Map<const Eigen::MatrixXd>(c.data(), n, n);
  p.exact = test::kernel_matrix(*p.kernel, points());
  return p;
}

/// Largest |implied − kernel|.
double accuracy(const json& gen_spec, const json& kernel_spec) {
  const Prepared p = prepare(gen_spec, kernel_spec);
  return test::max_abs_error(p.implied, p.exact);
}

/// Realizations against the implied covariance: largest standardized error (≈ 4.5 expected for
/// 23,436 entries) and largest |mean|·√R.
void check_consistency(const json& gen_spec, const json& kernel_spec, std::size_t realizations) {
  const Prepared p = prepare(gen_spec, kernel_spec);
  const auto m = test::realize_moments(*p.generator, points().size(), realizations);
  CHECK(test::max_standardized_error(m.cov, p.implied, realizations) < 5.5);
  CHECK(m.mean.cwiseAbs().maxCoeff() * std::sqrt(static_cast<double>(realizations)) < 5.0);
}

}  // namespace

TEST_CASE("cholesky: exact for every kernel, and realizations match the kernel within sampling error") {
  for (const auto& k : {kSquaredExponential, kExponential, kMatern, kAnisotropic}) {
    CAPTURE(k.dump());
    CHECK(accuracy({{"type", "cholesky"}}, k) < 1e-12);
    check_consistency({{"type", "cholesky"}}, k, 4000);
  }
}

TEST_CASE("kronecker and fft: exact on their grid, so both have the same, second-order interpolation error") {
  for (const auto& k : {kSquaredExponential, kAnisotropic}) {
    CAPTURE(k.dump());
    const double kron6 = accuracy({{"type", "kronecker"}, {"points_per_theta", 6}}, k);
    const double fft6 = accuracy({{"type", "fft"}, {"points_per_theta", 6}}, k);
    const double kron12 = accuracy({{"type", "kronecker"}}, k);  // the default since stop 28
    CHECK(kron6 < 0.035);  // documented: 0.03 at 6 nodes per θ
    CHECK(fft6 == doctest::Approx(kron6).epsilon(1e-6));
    // Trilinear interpolation is second order: halving the spacing divides the error by ~4.
    CHECK(kron6 / kron12 > 3.5);
    CHECK(kron6 / kron12 < 4.5);
  }
}

TEST_CASE("fft: rough kernels carry a larger interpolation error, documented per kernel") {
  CHECK(accuracy({{"type", "fft"}}, kMatern) < 0.08);
  CHECK(accuracy({{"type", "fft"}}, kExponential) < 0.18);
  CHECK(accuracy({{"type", "fft"}, {"points_per_theta", 12}}, kExponential) < 0.11);
}

TEST_CASE("kronecker refuses a kernel that is not separable, saying what to use") {
  const auto k = test::kernel(kExponential);
  auto gen = test::generator({{"type", "kronecker"}});
  uq::FieldReport report;
  CHECK_THROWS_WITH_AS(gen->prepare(points(), *k, report), doctest::Contains("needs a separable kernel"), uq::InputError);
}

TEST_CASE("mlem: estimation error within its documented bounds and falling with the neighbour count") {
  // 20 coarse points: the other 196 are estimated. Documented (docs/theory.md) for k = 32.
  const struct { json kernel; double bound; } cases[] = {
      {kSquaredExponential, 0.09}, {kAnisotropic, 0.07}, {kExponential, 0.03}, {kMatern, 0.045}};
  for (const auto& c : cases) {
    CAPTURE(c.kernel.dump());
    const double e8 = accuracy({{"type", "mlem"}, {"coarse_points", 20}, {"neighbours", 8}}, c.kernel);
    const double e32 = accuracy({{"type", "mlem"}, {"coarse_points", 20}, {"neighbours", 32}}, c.kernel);
    const double e64 = accuracy({{"type", "mlem"}, {"coarse_points", 20}, {"neighbours", 64}}, c.kernel);
    CHECK(e32 < c.bound);
    CHECK(e8 > e32);
    CHECK(e64 < e32);
  }
  // All points in the coarse set: exact.
  CHECK(accuracy({{"type", "mlem"}, {"coarse_points", 216}}, kSquaredExponential) < 1e-12);
}

TEST_CASE("realizations of kronecker, fft and mlem have mean 0 and their implied covariance") {
  // The former defaults (6 nodes per θ, 32 neighbours): what is checked here — realizations agree
  // with the implied covariance — holds at any setting, and these are 8 x / 4 x cheaper.
  check_consistency({{"type", "kronecker"}, {"points_per_theta", 6}}, kAnisotropic, 3000);
  check_consistency({{"type", "fft"}}, kSquaredExponential, 1500);
  check_consistency({{"type", "fft"}}, kExponential, 1500);
  check_consistency({{"type", "mlem"}, {"coarse_points", 20}, {"neighbours", 32}}, kSquaredExponential, 3000);
  check_consistency({{"type", "mlem"}, {"coarse_points", 20}, {"neighbours", 32}}, kMatern, 3000);
}

TEST_CASE("auto: picks cholesky for few points and says so") {
  const auto k = test::kernel(kSquaredExponential);
  auto gen = test::generator({{"type", "auto"}});
  uq::FieldReport report;
  gen->prepare(points(), *k, report);
  CHECK(report.front().first == "auto_choice");
  CHECK(report.front().second == 1.0);
  auto forced = test::generator({{"type", "auto"}, {"cholesky_up_to", 10}});
  uq::FieldReport forced_report;
  forced->prepare(points(), *k, forced_report);
  CHECK(forced_report.front().second == 2.0);  // separable kernel: kronecker
  const auto ek = test::kernel(kExponential);
  auto rough = test::generator({{"type", "auto"}, {"cholesky_up_to", 10}});
  uq::FieldReport rough_report;
  rough->prepare(points(), *ek, rough_report);
  CHECK(rough_report.front().second == 3.0);  // otherwise: mlem
}

TEST_CASE("empirical correlation versus lag along each axis matches an anisotropic kernel") {
  const auto k = test::kernel(kAnisotropic);
  for (int axis = 0; axis < 3; ++axis) {
    CAPTURE(axis);
    std::vector<uq::Point3> line;
    for (int i = 0; i < 12; ++i) {
      uq::Point3 p{0, 0, 0};
      p[static_cast<std::size_t>(axis)] = 0.15 * i;
      line.push_back(p);
    }
    for (const char* name : {"cholesky", "mlem", "kronecker", "fft"}) {
      CAPTURE(name);
      json spec = {{"type", name}};
      if (std::string(name) == "mlem") spec["coarse_points"] = 3;
      auto gen = test::generator(spec);
      uq::FieldReport report;
      gen->prepare(line, *k, report);
      const auto m = test::realize_moments(*gen, line.size(), 3000, 21);
      // Allowance 0.035: the grid generators' interpolation error (above); sampling sd √((1 + ρ²)/R).
      for (int i = 1; i < 12; ++i) {
        const double rho = k->correlation(line[0], line[static_cast<std::size_t>(i)]);
        CHECK(std::abs(m.cov(0, i) - rho) < 0.035 + 5 * std::sqrt((1 + rho * rho) / 3000.0));
      }
      for (int i = 0; i < 12; ++i) CHECK(std::abs(m.cov(i, i) - 1.0) < 5 * std::sqrt(2.0 / 3000.0));
    }
  }
}
