// The variance of a field's spatial average (fields/analysis/average_variance.hpp): Mehler's
// series against closed forms, and against an exact generator's realizations.

#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_statistics_double.h>

#include "tests/field_support.hpp"
#include "tests/support.hpp"
#include "fields/analysis/average_variance.hpp"

using namespace rdea;

namespace {

// The sample variance of `v` lies inside its two-sided 99.9 % χ² interval around `expected`.
void check_variance(const std::vector<double>& v, double expected) {
  const double dof = static_cast<double>(v.size() - 1);
  const double ss = gsl_stats_variance(v.data(), 1, v.size()) * dof;
  CAPTURE(ss / dof);
  CAPTURE(expected);
  CHECK(ss / expected > gsl_cdf_chisq_Pinv(0.0005, dof));
  CHECK(ss / expected < gsl_cdf_chisq_Pinv(0.9995, dof));
}

}  // namespace

TEST_CASE("field average: Mehler's terms are a normal's variance, a lognormal's series, and sum to the paper's Beta variance") {
  // Normal: T is linear, so b_1 = σ² and no other term.
  const auto normal = test::distribution({{"type", "normal"}, {"mean", 1.0}, {"std", 0.3}});
  const auto bn = fields::hermite_variance_terms(*normal, 6);
  CHECK(bn[0] == doctest::Approx(0.09).epsilon(1e-10));
  for (std::size_t k = 1; k < bn.size(); ++k) CHECK(std::abs(bn[k]) < 1e-14);
  // Lognormal exp(μ + sZ): Cov = m² (e^{s²ρ} − 1), so b_k = m² s^{2k}/k!.
  const auto lognormal = test::distribution({{"type", "lognormal"}, {"mean", 2.0}, {"cov", 0.5}});
  const double s2 = std::log1p(0.25);
  const auto bl = fields::hermite_variance_terms(*lognormal, 6);
  double expected = 4.0, sum = 0.0;
  for (std::size_t k = 0; k < bl.size(); ++k) {
    expected *= s2 / static_cast<double>(k + 1);
    CAPTURE(k);
    CHECK(bl[k] == doctest::Approx(expected).epsilon(1e-8));
    sum += bl[k];
  }
  CHECK(sum == doctest::Approx(4.0 * std::expm1(s2)).epsilon(1e-6));  // Var = m²(e^{s²} − 1), 6 terms
  // The paper's Beta(1.86, 3.78) (mean 1, COV 0.3): nearly linear; 8 terms hold its variance.
  const auto beta = test::distribution({{"type", "beta"}, {"a", 1.86}, {"b", 3.78}, {"mean", 1.0}, {"cov", 0.3}});
  const auto bb = fields::hermite_variance_terms(*beta, 8);
  double captured = 0.0;
  for (double b : bb) captured += b;
  CHECK(captured == doctest::Approx(0.09).epsilon(1e-4));
  CHECK(bb[0] / 0.09 > 0.95);  // the linear term carries most of it
}

TEST_CASE("field average: on two points the pair sums are (2 + 2 rho^k) / 4") {
  const std::vector<uq::Point3> points = {{0, 0, 0}, {0.004, 0.002, -0.003}};
  const auto kernel = test::kernel({{"type", "squared_exponential"}, {"theta", 0.01}});
  const double rho = kernel->correlation(points[0], points[1]);
  const auto normal = test::distribution({{"type", "normal"}, {"mean", 0.0}, {"std", 1.0}});
  const auto r = fields::average_variance(points, *kernel, *normal, 4);
  for (int k = 1; k <= 4; ++k) CHECK(r.pair_sums[static_cast<std::size_t>(k - 1)] == doctest::Approx((2 + 2 * std::pow(rho, k)) / 4));
  CHECK(r.gaussian == doctest::Approx((1 + rho) / 2));
  CHECK(r.translated == doctest::Approx((1 + rho) / 2));
}

TEST_CASE("field average: realizations of an exact generator (cholesky) have the theory's variance of the average") {
  // 343 points in a 21 mm cube at θ = 10 mm, the paper's Beta marginal, 4000 realizations.
  const auto points = test::jittered_points(7, 7, 7, 0.003);
  const auto kernel = test::kernel({{"type", "squared_exponential"}, {"theta", 0.01}});
  const auto beta = test::distribution({{"type", "beta"}, {"a", 1.86}, {"b", 3.78}, {"mean", 1.0}, {"cov", 0.3}});
  auto gen = test::generator({{"type", "cholesky"}});
  uq::FieldReport report;
  gen->prepare(points, *kernel, report);
  const int R = 4000;
  std::vector<double> g(points.size()), gauss, translated;
  for (int r = 0; r < R; ++r) {
    uq::Stream stream(11, static_cast<std::uint64_t>(r), uq::StreamPurpose::fields);
    gen->generate(stream, g, report);
    double sg = 0, sx = 0;
    for (double z : g) {
      sg += z;
      sx += uq::from_standard_normal(*beta, z);
    }
    gauss.push_back(sg / static_cast<double>(g.size()));
    translated.push_back(sx / static_cast<double>(g.size()));
  }
  const auto theory = fields::average_variance(points, *kernel, *beta);
  CHECK(theory.truncation < 1e-4 * 0.09);
  check_variance(gauss, theory.gaussian);
  check_variance(translated, theory.translated);
  // The average of a correlated field varies far more than that of independent values.
  CHECK(theory.translated > 20 * 0.09 / static_cast<double>(points.size()));
}

TEST_CASE("field average: the default generators (auto, and the paper study's mlem) give the spatial average's variance") {
  // The paper's field (θ = 10 mm) over a quarter of its sample (29 × 29 × 58 mm, 3,925 points at
  // the paper's density: above auto's Cholesky limit, so auto takes kronecker). Exact, no
  // sampling: Var(ḡ) = 1ᵀ K 1 / n² from the covariance K each generator implies at the points,
  // against the kernel's S_1. Within 2 % (1 % in the COV).
  uq::Stream s(3, 0, uq::StreamPurpose::model);
  std::vector<uq::Point3> points(3925);
  for (auto& p : points) p = {0.029 * s.uniform(), 0.029 * s.uniform(), 0.058 * s.uniform()};
  const auto kernel = test::kernel({{"type", "squared_exponential"}, {"theta", 0.01}});
  const auto normal = test::distribution({{"type", "normal"}, {"mean", 0.0}, {"std", 1.0}});
  const double exact = fields::average_variance(points, *kernel, *normal, 1).gaussian;
  const nlohmann::json paper = nlohmann::json::parse(test::read_text(std::filesystem::path(RDEA_SOURCE_DIR) / "studies" / "paper.json"));
  const auto implied = [&](const nlohmann::json& spec) {
    auto gen = test::generator(spec);
    uq::FieldReport report;
    gen->prepare(points, *kernel, report);
    const std::vector<double> K = gen->implied_covariance();
    REQUIRE(K.size() == points.size() * points.size());
    double sum = 0.0;
    for (double k : K) sum += k;
    return sum / (static_cast<double>(points.size()) * static_cast<double>(points.size())) / exact;
  };
  // auto's choice here (kronecker at its default 12 nodes per θ: 1.019 when written) and the paper
  // study's generator.
  for (const nlohmann::json& spec : {nlohmann::json{{"type", "kronecker"}}, paper["fields"]["alpha"]["generator"]}) {
    CAPTURE(spec.dump());
    CHECK(implied(spec) == doctest::Approx(1.0).epsilon(0.025));
  }
  // The check has the power to see the former defaults' bias: 6 nodes per θ (1.074 when written)
  // and mlem's 32 neighbours (0.961; its bias grows with the point count: −11 % in the COV over
  // the paper's whole sample).
  CHECK(implied({{"type", "kronecker"}, {"points_per_theta", 6}}) > 1.05);
  CHECK(implied({{"type", "mlem"}, {"neighbours", 32}}) < 0.975);
}
