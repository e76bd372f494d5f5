// The strength envelope (/sweep/envelope, uq/statistics/strength_envelope.*): Mohr-Coulomb and
// Hoek-Brown fits recover the c, phi and m_i that generated exact peaks, the per-realization
// envelopes pair the design points by sample index, and a sweep that cannot pair them is refused.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "tests/field_support.hpp"
#include "tests/support.hpp"
#include "uq/calibration/calibration_envelope.hpp"
#include "uq/store/hdf5_file.hpp"
#include "uq/statistics/strength_envelope.hpp"
#include "uq/sweep/sweep.hpp"

using namespace rdea;
using nlohmann::json;

namespace {

// sigma_1 of Mohr-Coulomb with cohesion c [Pa] and friction angle phi [degrees].
double mohr_coulomb(double s3, double c, double phi_deg) {
  const double s = std::sin(phi_deg * std::numbers::pi / 180.0);
  const double n = (1 + s) / (1 - s);
  return 2 * c * std::sqrt(n) + n * s3;
}

double hoek_brown(double s3, double sigma_ci, double mi) { return s3 + sigma_ci * std::sqrt(mi * s3 / sigma_ci + 1); }

}  // namespace

TEST_CASE("strength envelope: the fits recover the c, phi and m_i of exact peaks") {
  const std::vector<double> s3 = {0, 1e6, 2e6, 5e6, 10e6};
  std::vector<double> s1;
  for (const double s : s3) s1.push_back(mohr_coulomb(s, 5e6, 30.0));
  const uq::MohrCoulombFit mc = uq::fit_mohr_coulomb(s3, s1);
  CHECK(mc.friction_angle == doctest::Approx(30.0).epsilon(1e-10));
  CHECK(mc.cohesion == doctest::Approx(5e6).epsilon(1e-10));
  CHECK(mc.slope == doctest::Approx(3.0).epsilon(1e-10));  // N_phi = (1 + 1/2)/(1 - 1/2)
  CHECK(mc.r2 == doctest::Approx(1.0).epsilon(1e-12));

  std::vector<double> hb;
  for (const double s : s3) hb.push_back(hoek_brown(s, 50e6, 12.0));
  const uq::HoekBrownFit given = uq::fit_hoek_brown(s3, hb, 50e6);
  CHECK(given.mi == doctest::Approx(12.0).epsilon(1e-10));
  const uq::HoekBrownFit free = uq::fit_hoek_brown(s3, hb, std::nullopt);
  CHECK(free.mi == doctest::Approx(12.0).epsilon(1e-9));
  CHECK(free.sigma_ci == doctest::Approx(50e6).epsilon(1e-10));

  // Peaks that rise by less than sigma_3 itself have no friction angle >= 0: refused, not NaN.
  CHECK_THROWS_WITH_AS(uq::fit_mohr_coulomb(s3, std::vector<double>{10e6, 10.5e6, 11e6, 12.5e6, 15e6}),
                       doctest::Contains("less than 1"), std::invalid_argument);
  CHECK_THROWS_AS(uq::fit_mohr_coulomb(std::vector<double>{1e6, 1e6}, std::vector<double>{3e6, 4e6}), std::invalid_argument);
}

TEST_CASE("strength envelope: per realization and of the mean peaks, with failed points left out") {
  // Realization i has cohesion c_i and 30 degrees; the mean peaks are Mohr-Coulomb with the mean c.
  const std::vector<double> s3 = {0, 2e6, 5e6};
  const std::vector<double> c = {4e6, 5e6, 6e6, 5.5e6, 4.5e6, 1e6};
  std::vector<std::vector<double>> peaks(s3.size());
  for (std::size_t k = 0; k < s3.size(); ++k) {
    for (const double ci : c) peaks[k].push_back(mohr_coulomb(s3[k], ci, 30.0));
  }
  peaks[1][5] = std::numeric_limits<double>::quiet_NaN();  // the last realization failed at 2 MPa
  const json e = uq::strength_envelope(s3, peaks, 0.95, 500, 7);
  CHECK(e["realizations"] == 5);
  const json& cohesion = e["per_realization"]["cohesion"];
  CHECK(cohesion["n"] == 5);
  CHECK(cohesion["mean"].get<double>() == doctest::Approx(5e6).epsilon(1e-10));
  CHECK(e["per_realization"]["friction_angle"]["std"].get<double>() < 1e-8);
  const json& mean = e["mean_envelope"];
  CHECK(mean["cohesion"]["value"].get<double>() == doctest::Approx(5e6).epsilon(1e-10));
  CHECK(mean["friction_angle"]["value"].get<double>() == doctest::Approx(30.0).epsilon(1e-10));
  const auto ci = mean["cohesion"]["interval"].get<std::vector<double>>();
  CHECK(ci[0] < 5e6);
  CHECK(ci[1] > 5e6);
  CHECK(ci[0] > 4e6);  // the bootstrap of five realizations spans their spread of the mean, not more
  CHECK(ci[1] < 6e6);
  CHECK(mean["resamples"] == 500);
}

TEST_CASE("strength envelope in a sweep: sample i of every point is realization i, unpaired sweeps are refused") {
  // analytic.linear y = sigma_3 + 2 x: its 'envelope' has slope 1 (phi = 0) and sigma_c = 2 x_i,
  // so realization i's cohesion is x_i exactly when the points pair samples by index.
  const auto dir = test::fresh_dir("sweep-envelope");
  json doc = {{"name", "envelope"},
              {"seed", 11},
              {"parameters", {{"x", {{"type", "uniform"}, {"lower", 1e6}, {"upper", 3e6}}}}},
              {"sampler", {{"type", "mc"}, {"samples", 12}}},
              {"model", {{"type", "analytic.linear"}, {"intercept", 0.0}, {"coefficients", {{"x", 2.0}}}}},
              {"sweep", {{"parameters", {{"/model/intercept", {0.0, 1e6, 4e6}}}}, {"envelope", {{"peak", "y"}}}}},
              {"output", {{"dir", (dir / "out").string()}, {"figures", false}}}};
  const uq::Study base = uq::build_study(doc, test::registry());
  const uq::Sweep sweep = uq::expand_sweep(base.resolved, test::registry(), {});
  REQUIRE(sweep.envelope.has_value());
  const auto result = uq::run_sweep(sweep, test::registry(), uq::RunOptions::quiet());
  const json& e = result.summary["envelope"];
  REQUIRE(e["realizations"] == 12);
  const auto x = uq::Hdf5File(dir / "out" / "point_000" / "results.h5", uq::Hdf5File::Mode::read_only).read_doubles("/inputs/x");
  const auto cohesion = uq::Hdf5File(dir / "out" / "results.h5", uq::Hdf5File::Mode::read_only).read_doubles("/envelope/cohesion");
  REQUIRE(cohesion.size() == 12);
  for (std::size_t i = 0; i < 12; ++i) CHECK(cohesion[i] == doctest::Approx(x[i]).epsilon(1e-9));
  CHECK(std::abs(e["mean_envelope"]["friction_angle"]["value"].get<double>()) < 1e-6);

  const auto refused = [&](json bad, const std::string& why) {
    CAPTURE(why);
    CHECK_THROWS_WITH_AS(uq::build_study(bad, test::registry()), doctest::Contains(why.c_str()), std::exception);
  };
  json independent = doc;
  independent["sweep"]["seeds"] = "independent";
  refused(independent, "'common'");
  json two = doc;
  two["sweep"]["parameters"]["/model/coefficients/x"] = json::array({1.0, 2.0});
  refused(two, "exactly one swept parameter");
  json missing = doc;
  missing["sweep"]["envelope"]["peak"] = "peak_stress";
  const uq::Study b = uq::build_study(missing, test::registry());
  CHECK_THROWS_WITH_AS(uq::expand_sweep(b.resolved, test::registry(), {}), doctest::Contains("/sweep/envelope/peak"),
                       std::exception);
}

TEST_CASE("strength envelope as calibration targets: the quantities of exact Mohr-Coulomb and Hoek-Brown peaks") {
  // Mohr-Coulomb peaks of c = 30 MPa, phi = 59 deg (Lac du Bonnet's, docs/research/flat_joint.md):
  // sigma_c = 2 c sqrt(N_phi), N_phi = (1 + sin phi) / (1 - sin phi).
  const std::vector<double> s3{0.0, 10e6, 20e6, 40e6};
  std::vector<double> mc;
  for (double s : s3) mc.push_back(mohr_coulomb(s, 30e6, 59.0));
  std::string why;
  json out = uq::envelope_outputs(s3, mc, why);
  CHECK(why.empty());
  const double sn = std::sin(59.0 * std::numbers::pi / 180.0), n = (1 + sn) / (1 - sn);
  CHECK(std::abs(out["friction_angle"]["mean"].get<double>() - 59.0) < 1e-9);
  CHECK(std::abs(out["cohesion"]["mean"].get<double>() / 30e6 - 1) < 1e-12);
  CHECK(std::abs(out["sigma_c"]["mean"].get<double>() / (2 * 30e6 * std::sqrt(n)) - 1) < 1e-12);
  // Hoek-Brown peaks of sigma_ci 200 MPa, m_i 29: with sigma_3 = 0 listed, sigma_ci is that peak and
  // the least-squares m_i is exact; without it both are fitted, again exactly.
  std::vector<double> hb;
  for (double s : s3) hb.push_back(hoek_brown(s, 200e6, 29.0));
  out = uq::envelope_outputs(s3, hb, why);
  CHECK(std::abs(out["m_i"]["mean"].get<double>() / 29.0 - 1) < 1e-12);
  const std::vector<double> confined(s3.begin() + 1, s3.end()), hb_confined(hb.begin() + 1, hb.end());
  out = uq::envelope_outputs(confined, hb_confined, why);
  CHECK(std::abs(out["m_i"]["mean"].get<double>() / 29.0 - 1) < 1e-9);
  // A point without a peak leaves every quantity out, and says so; a slope below 1 (no friction)
  // leaves Mohr-Coulomb's out.
  mc[2] = std::nan("");
  out = uq::envelope_outputs(s3, mc, why);
  CHECK(out.empty());
  CHECK(why.find("no mean peak") != std::string::npos);
  out = uq::envelope_outputs({0.0, 10e6}, {100e6, 105e6}, why);
  CHECK_FALSE(out.contains("friction_angle"));
  CHECK(why.find("Mohr-Coulomb") != std::string::npos);
}
