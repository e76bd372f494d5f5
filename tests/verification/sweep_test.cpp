#include <doctest/doctest.h>

#include <cmath>

#include "tests/field_support.hpp"
#include "tests/support.hpp"
#include "uq/store/hdf5_file.hpp"
#include "uq/sweep/sweep.hpp"

using namespace rdea;
using nlohmann::json;

namespace {

json line_study(const std::filesystem::path& out, std::size_t samples) {
  // A Gaussian field (normal marginal, mean 0) on 40 points along a 0.1 m line, exact generator.
  return {{"name", "vanmarcke"},
          {"seed", 99},
          {"sampler", {{"type", "mc"}, {"samples", samples}}},
          {"fields",
           {{"g",
             {{"kernel", {{"type", "squared_exponential"}, {"theta", 0.01}}},
              {"generator", {{"type", "cholesky"}}},
              {"marginal", {{"type", "normal"}, {"mean", 0.0}, {"std", 1.0}}}}}}},
          {"model", {{"type", "fields.probe"}, {"lower", {0, 0, 0}}, {"upper", {0.1, 0, 0}}, {"n", {40, 1, 1}}, {"series", false}}},
          {"sweep",
           {{"parameters",
             {{"/fields/g/marginal/std", {0.5, 2.0}}, {"/fields/g/kernel/theta", {{"from", 0.005}, {"to", 0.08}, {"n", 3}, {"spacing", "log"}}}}}}},
          {"output", {{"dir", out.string()}, {"figures", false}}}};
}

/// Variance of the average of a unit-variance squared-exponential field over n equally spaced
/// points on [0, T]: (1/n²) Σ_ij ρ(x_i − x_j).
double discrete_variance_function(std::size_t n, double length, double theta) {
  double s = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      const double d = length * (static_cast<double>(i) - static_cast<double>(j)) / static_cast<double>(n - 1);
      s += std::exp(-M_PI * d * d / (theta * theta));
    }
  }
  return s / static_cast<double>(n * n);
}

/// Vanmarcke's variance function of the continuous average over a line of length T:
/// γ(T) = (2/T²) ∫₀ᵀ (T − τ) ρ(τ) dτ = (2/T²)[T √π erf(√a T)/(2√a) − (1 − e^(−aT²))/(2a)], a = π/θ².
double vanmarcke(double length, double theta) {
  const double a = M_PI / (theta * theta);
  return 2.0 / (length * length) *
         (length * std::sqrt(M_PI) * std::erf(std::sqrt(a) * length) / (2 * std::sqrt(a)) - (1 - std::exp(-a * length * length)) / (2 * a));
}

}  // namespace

TEST_CASE("vanmarcke: the discrete average tends to the continuous variance function") {
  for (const double theta : {0.005, 0.02, 0.08}) {
    CHECK(discrete_variance_function(2000, 0.1, theta) == doctest::Approx(vanmarcke(0.1, theta)).epsilon(2e-3));
  }
  CHECK(vanmarcke(1e-6, 0.01) == doctest::Approx(1.0).epsilon(1e-6));  // no averaging over a point
  CHECK(vanmarcke(10.0, 0.01) == doctest::Approx(0.01 / 10.0).epsilon(1e-3));  // γ → θ/T for T ≫ θ
}

TEST_CASE("sweep over std x theta on fields.probe reproduces the variance reduction of spatial averaging") {
  const auto dir = test::fresh_dir("sweep-vanmarcke");
  const std::size_t r = 600;
  const json doc = line_study(dir / "out", r);
  const uq::Study base = uq::build_study(doc, test::registry());
  const uq::Sweep sweep = uq::expand_sweep(base.resolved, test::registry(), {});
  REQUIRE(sweep.points.size() == 6);
  const auto result = uq::run_sweep(sweep, test::registry(), uq::RunOptions::quiet());
  REQUIRE(result.points.size() == 6);
  for (const auto& point : result.summary["sweep"]["points"]) {
    const double theta = point["values"]["/fields/g/kernel/theta"].get<double>();
    const double sd = point["values"]["/fields/g/marginal/std"].get<double>();
    CAPTURE(theta);
    CAPTURE(sd);
    const double expected = sd * sd * discrete_variance_function(40, 0.1, theta);
    const double got = std::pow(point["outputs"]["g_mean"]["std"].get<double>(), 2);
    // Sample variance of R normal values: sd √(2/(R − 1)) relative.
    CHECK(std::abs(got - expected) < 4 * expected * std::sqrt(2.0 / (r - 1)));
  }
  uq::Hdf5File f(dir / "out" / "results.h5", uq::Hdf5File::Mode::read_only);
  CHECK(f.read_string_attribute("/", "format") == "rdea-sweep");
  CHECK(f.read_doubles("/values/fields.g.kernel.theta").size() == 6);
  CHECK(f.read_doubles("/outputs/g_mean/std").size() == 6);
  CHECK(std::filesystem::exists(dir / "out" / "point_005" / "results.h5"));
}

TEST_CASE("sweep: bad pointers, zip lengths and out-of-range design points are reported with their paths") {
  const auto dir = test::fresh_dir("sweep-bad");
  auto expect = [&](json doc, const std::string& path, const std::string& gist) {
    CAPTURE(gist);
    bool thrown = false;
    try {
      const uq::Study base = uq::build_study(doc, test::registry());
      (void)uq::expand_sweep(base.resolved, test::registry(), {});
    } catch (const uq::InputError& e) {
      thrown = true;
      CAPTURE(e.what());
      CHECK(e.issues()[0].path == path);
      CHECK(e.issues()[0].message.find(gist) != std::string::npos);
    }
    CHECK(thrown);
  };
  json doc = line_study(dir / "a", 5);
  doc["sweep"]["parameters"] = {{"/fields/g/marginal/sdt", {1.0}}};
  expect(doc, "/sweep/parameters/~1fields~1g~1marginal~1sdt", "names no value of the study");
  doc["sweep"]["parameters"] = {{"/fields/g/marginal/std", {1.0, 2.0}}, {"/fields/g/kernel/theta", {0.01}}};
  doc["sweep"]["design"] = "zip";
  expect(doc, "/sweep/parameters/~1fields~1g~1marginal~1std", "a 'zip' design needs 1");
  doc["sweep"]["design"] = "factorial";
  doc["sweep"]["parameters"] = {{"/fields/g/marginal/std", {1.0, -2.0}}};
  expect(doc, "/fields/g/marginal/std", "must be > 0; got -2.0 [in design point 1 (/fields/g/marginal/std = -2.0)]");
  doc["sweep"]["parameters"] = {{"/output/dir", {"x"}}};
  expect(doc, "/sweep/parameters/~1output~1dir", "cannot sweep /sweep, /output or /execution");
}

TEST_CASE("sweep: a Sobol' design fills the box of the ranges — a list in it is an error") {
  const auto dir = test::fresh_dir("sweep-sobol");
  json doc = line_study(dir / "a", 5);
  doc["sweep"] = {{"design", "sobol"},
                  {"points", 8},
                  {"parameters",
                   {{"/fields/g/marginal/std", {{"from", 0.5}, {"to", 2.5}}},
                    {"/fields/g/kernel/theta", {{"from", 0.005}, {"to", 0.08}, {"spacing", "log"}}}}}};
  const uq::Study base = uq::build_study(doc, test::registry());
  const uq::Sweep sweep = uq::expand_sweep(base.resolved, test::registry(), {});
  REQUIRE(sweep.points.size() == 8);
  // The pointers are in sorted order: theta (kernel) before std (marginal).
  REQUIRE(sweep.pointers[0] == "/fields/g/kernel/theta");
  // Sobol' points 1.. of a 2-D sequence: (1/2, 1/2), (3/4, 1/4), (1/4, 3/4), ...
  CHECK(sweep.points[0].values[0].get<double>() == doctest::Approx(0.005 * std::pow(16.0, 0.5)));
  CHECK(sweep.points[0].values[1].get<double>() == doctest::Approx(1.5));
  CHECK(sweep.points[1].values[0].get<double>() == doctest::Approx(0.005 * std::pow(16.0, 0.75)));
  CHECK(sweep.points[1].values[1].get<double>() == doctest::Approx(1.0));
  // Stratified: in each half of each range there are exactly 4 of the 8 points.
  for (std::size_t j = 0; j < 2; ++j) {
    int low = 0;
    for (const auto& p : sweep.points) {
      const double v = p.values[j].get<double>();
      low += (j == 0 ? v < 0.005 * 4.0 : v < 1.5) ? 1 : 0;
    }
    CHECK(low == 4);
  }
  doc["sweep"]["parameters"]["/fields/g/marginal/std"] = {1.0, 2.0};
  bool thrown = false;
  try {
    (void)uq::build_study(doc, test::registry());
  } catch (const uq::InputError& e) {
    thrown = true;
    CHECK(std::string(e.what()).find("a 'sobol' design needs a range") != std::string::npos);
  }
  CHECK(thrown);
}
