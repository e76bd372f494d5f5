// dem.ucs micro-parameters taken per sample from the study's /parameters (from_parameters), and
// the alpha_mean output that serves as a control variate.
#include <doctest/doctest.h>

#include "apps/components.hpp"
#include "dem/models/ucs_recorder.hpp"
#include "tests/support.hpp"
#include "uq/store/hdf5_file.hpp"
#include "uq/run/runner.hpp"
#include "uq/sweep/sweep.hpp"

using namespace rdea;
using nlohmann::json;

namespace {

const uq::Registry& registry() {
  static const auto r = app::make_registry();
  return r;
}

json small_ucs(const std::filesystem::path& dir, const std::string& name) {
  return {{"name", name},
          {"seed", 9},
          {"sampler", {{"type", "mc"}, {"samples", 2}}},
          {"model", {{"type", "dem.ucs"}, {"particles", 600}, {"porosity", 0.45}, {"strain_rate", 4.0}, {"store_alpha", false},
                     {"cache_dir", (dir / "cache").string()}}},
          {"output", {{"dir", (dir / name).string()}, {"figures", false}}}};
}

std::vector<double> column(const std::filesystem::path& h5, const std::string& path) {
  return uq::Hdf5File(h5, uq::Hdf5File::Mode::read_only).read_doubles(path);
}

uq::RunResult run(const json& j) {
  uq::Study study = uq::build_study(j, registry());
  return uq::run_study(study, uq::RunOptions::quiet());
}

}  // namespace

TEST_CASE("dem.ucs from_parameters: each sample runs with its parameter values, bitwise as if they were the model's own") {
  const auto dir = test::fresh_dir("ucs-parameters");
  json bound = small_ucs(dir, "bound");
  bound["parameters"] = {{"c", {{"type", "uniform"}, {"lower", 10e6}, {"upper", 16e6}}},
                         {"t", {{"type", "uniform"}, {"lower", 0.4}, {"upper", 0.8}}},
                         {"lam", {{"type", "uniform"}, {"lower", 0.8}, {"upper", 1.2}}}};
  bound["model"]["from_parameters"] = {{"bond_strength", "c"}, {"tan_phi", "t"}, {"radius_multiplier", "lam"}};
  const auto b = run(bound);
  REQUIRE(b.n_done == 2);
  const auto h5 = dir / "bound" / "results.h5";
  for (std::size_t k = 0; k < 2; ++k) {
    json fixed = small_ucs(dir, "fixed" + std::to_string(k));
    fixed["sampler"]["samples"] = 1;
    fixed["model"]["bond_strength"] = column(h5, "/inputs/c")[k];
    fixed["model"]["tan_phi"] = column(h5, "/inputs/t")[k];
    fixed["model"]["radius_multiplier"] = column(h5, "/inputs/lam")[k];
    const auto f = run(fixed);
    REQUIRE(f.n_done == 1);
    const auto h = dir / ("fixed" + std::to_string(k)) / "results.h5";
    for (const std::string out : {"ucs", "young_modulus", "strain_at_ucs"}) {
      CHECK(column(h, "/outputs/" + out)[0] == column(h5, "/outputs/" + out)[k]);  // bitwise
    }
  }
  // Different bond strengths give different strengths: the binding is used.
  CHECK(column(h5, "/outputs/ucs")[0] != column(h5, "/outputs/ucs")[1]);
}

TEST_CASE("dem.ucs from_parameters: a key that cannot vary, or an unknown parameter, is an input error at its path") {
  const auto dir = test::fresh_dir("ucs-parameters-bad");
  json s = small_ucs(dir, "bad");
  s["parameters"] = {{"c", {{"type", "uniform"}, {"lower", 10e6}, {"upper", 16e6}}}};
  s["model"]["from_parameters"] = {{"particles", "c"}, {"bond_strength", "cc"}};
  try {
    uq::build_study(s, registry());
    FAIL("expected an InputError");
  } catch (const uq::InputError& e) {
    REQUIRE(e.issues().size() == 2);
    CHECK(e.issues()[0].path == "/model/from_parameters/bond_strength");
    CHECK(e.issues()[0].message.find("no parameter named 'cc' in /parameters (did you mean 'c'?)") != std::string::npos);
    CHECK(e.issues()[1].path == "/model/from_parameters/particles");
    CHECK(e.issues()[1].message.find("cannot be taken from a parameter; allowed: young_modulus") != std::string::npos);
  }
}

TEST_CASE("dem.ucs from_parameters: a sample value outside the key's range fails that sample and says why") {
  const auto dir = test::fresh_dir("ucs-parameters-range");
  json s = small_ucs(dir, "range");
  s["sampler"]["samples"] = 1;
  s["parameters"] = {{"nu", {{"type", "uniform"}, {"lower", 0.6}, {"upper", 0.7}}}};
  s["model"]["from_parameters"] = {{"poisson", "nu"}};
  const auto r = run(s);
  CHECK(r.n_done == 0);
  CHECK(r.n_failed == 1);
  CHECK(r.summary.dump().find("/model/from_parameters/poisson: the sample's value 0.6") != std::string::npos);
}

TEST_CASE("dem.ucs alpha_mean is the particles' mean alpha (1 without a field)") {
  const auto dir = test::fresh_dir("ucs-alpha-mean");
  json s = small_ucs(dir, "field");
  s["model"]["store_alpha"] = true;
  s["model"]["alpha_field"] = "alpha";
  s["fields"] = {{"alpha",
                  {{"kernel", {{"type", "squared_exponential"}, {"theta", 0.005}}},
                   {"marginal", {{"type", "beta"}, {"a", 1.86}, {"b", 3.78}, {"mean", 1.0}, {"cov", 0.3}}}}}};
  REQUIRE(run(s).n_done == 2);
  const auto h = dir / "field" / "results.h5";
  const auto alpha = column(h, "/series/alpha/values");  // 2 rows of one value per particle
  const auto mean = column(h, "/outputs/alpha_mean");
  REQUIRE(alpha.size() % 2 == 0);
  const std::size_t n = alpha.size() / 2;
  for (std::size_t k = 0; k < 2; ++k) {
    double sum = 0;
    for (std::size_t i = 0; i < n; ++i) sum += alpha[k * n + i];
    CHECK(mean[k] == doctest::Approx(sum / static_cast<double>(n)).epsilon(1e-13));
    CHECK(mean[k] != 1.0);
  }
  json u = small_ucs(dir, "uniform");
  u["sampler"]["samples"] = 1;
  REQUIRE(run(u).n_done == 1);
  CHECK(column(dir / "uniform" / "results.h5", "/outputs/alpha_mean")[0] == 1.0);
}

TEST_CASE("sensitivity studies write their figures: a COV x theta sweep and a Sobol' study of micro-parameters") {
  if (!std::filesystem::exists("/usr/bin/python3")) return;  // figures need Debian's python3-matplotlib
  const auto dir = test::fresh_dir("sensitivity-figures");
  json beta = {{"type", "beta"}, {"a", 1.86}, {"b", 3.78}, {"mean", 1.0}, {"cov", 0.1}};
  json beta2 = beta;
  beta2["cov"] = 0.3;
  json field = small_ucs(dir, "field");
  field["sampler"]["samples"] = 4;
  field["fields"] = {{"alpha", {{"kernel", {{"type", "squared_exponential"}, {"theta", 0.005}}}, {"marginal", beta}}}};
  field["model"]["alpha_field"] = "alpha";
  field["statistics"] = json::array({{{"type", "percentiles"}, {"levels", {5, 50, 95}}},
                                     {{"type", "control_variate"}, {"outputs", {"ucs", "young_modulus", "strain_at_ucs"}},
                                      {"control", "alpha_mean"}, {"control_mean", 1.0}}});
  field["sweep"] = {{"design", "zip"},
                    {"parameters",
                     {{"/fields/alpha/marginal", {{{"type", "constant"}, {"value", 1.0}}, beta, beta, beta2, beta2}},
                      {"/fields/alpha/kernel/theta", {0.01, 0.0, 10.0, 0.0, 10.0}},
                      {"/sampler/samples", {1, 4, 4, 4, 4}}}}};
  field["output"]["figures"] = true;
  test::write_text(dir / "field.json", field.dump());
  const auto f = test::run_rdea("run '" + (dir / "field.json").string() + "' --progress none");
  CAPTURE(f.output);
  REQUIRE(f.exit_code == 0);
  for (const char* png : {"sensitivity_mean_ratio", "sensitivity_cov", "sensitivity_ucs_percentiles", "sensitivity_heatmaps"}) {
    CHECK(std::filesystem::exists(dir / "field" / "figures" / (std::string(png) + ".png")));
  }
  const std::string tables = test::read_text(dir / "field" / "figures" / "sensitivity_tables.md");
  CHECK(tables.find("| 0.3 | 10 m | 4 |") != std::string::npos);
  CHECK(tables.find("## Common random numbers") != std::string::npos);

  json micro = small_ucs(dir, "micro");
  micro["parameters"] = {{"c", {{"type", "uniform"}, {"lower", 10e6}, {"upper", 16e6}}},
                         {"E", {{"type", "uniform"}, {"lower", 2.5e9}, {"upper", 3.5e9}}}};
  micro["model"]["from_parameters"] = {{"bond_strength", "c"}, {"young_modulus", "E"}};
  micro["sampler"] = {{"type", "saltelli"}, {"base_samples", 4}, {"base", "mc"}};
  micro["statistics"] = json::array({{{"type", "sobol_indices"}, {"bootstrap", 20}}});
  micro["output"]["figures"] = true;
  test::write_text(dir / "micro.json", micro.dump());
  const auto m = test::run_rdea("run '" + (dir / "micro.json").string() + "' --progress none");
  CAPTURE(m.output);
  REQUIRE(m.exit_code == 0);
  CHECK(std::filesystem::exists(dir / "micro" / "figures" / "sensitivity_sobol.png"));
  CHECK(test::read_text(dir / "micro" / "figures" / "sensitivity_tables.md").find("| c |") != std::string::npos);
}

TEST_CASE("dem.ucs vtk_dir: a relative path is inside the output directory, so each sweep point keeps its own files") {
  const auto dir = test::fresh_dir("ucs-vtk-sweep");
  json s = small_ucs(dir, "swept");
  s["sampler"]["samples"] = 1;
  s["model"]["vtk_dir"] = "vtk";
  s["sweep"] = {{"design", "zip"}, {"parameters", {{"/model/bond_strength", {13e6, 15e6}}}}};
  const uq::Study base = uq::build_study(s, registry());
  const uq::Sweep sweep = uq::expand_sweep(base.resolved, registry(), {});
  REQUIRE(sweep.points.size() == 2);
  const auto swept = uq::run_sweep(sweep, registry(), uq::RunOptions::quiet());
  REQUIRE(swept.points.size() == 2);
  const auto file = [&](int k) { return dir / "swept" / ("point_00" + std::to_string(k)) / "vtk" / "sample_0_particles.vtu"; };
  REQUIRE(std::filesystem::exists(file(0)));
  REQUIRE(std::filesystem::exists(file(1)));
  CHECK(test::read_text(file(0)) != test::read_text(file(1)));  // the two points' own final states
  CHECK_FALSE(std::filesystem::exists("vtk/sample_0_particles.vtu"));  // nothing in the working directory
}

TEST_CASE("dem.ucs damage_zone_bounds: an alpha just outside rounded bounds is fitted, one well outside fails the fit with its reason") {
  // The paper's Beta support [0.45773, 2.10203] written as [0.458, 2.102] left the field's rarest
  // values outside, and one such particle failed a 67-s paper-size realization.
  const auto dir = test::fresh_dir("ucs-beta-bounds");
  const auto study = [&](const std::string& name, double lower) {
    json s = small_ucs(dir, name);
    s["sampler"]["samples"] = 1;
    s["model"]["store_alpha"] = true;
    s["model"]["alpha_field"] = "alpha";
    s["model"]["damage_zone_bounds"] = {lower, 2.102};
    s["fields"] = {{"alpha",
                    {{"kernel", {{"type", "squared_exponential"}, {"theta", 0.005}}},
                     {"marginal", {{"type", "beta"}, {"a", 1.86}, {"b", 3.78}, {"mean", 1.0}, {"cov", 0.3}}}}}};
    return s;
  };
  REQUIRE(run(study("first", 0.3)).n_done == 1);
  const auto zone = column(dir / "first" / "results.h5", "/series/damage_zone_alpha/values");
  double lowest = 1e300;
  const auto n = static_cast<std::size_t>(column(dir / "first" / "results.h5", "/series/damage_zone_alpha/length")[0]);
  for (std::size_t i = 0; i < n; ++i) lowest = std::min(lowest, zone[i]);
  const double tol = dem::kBetaBoundsTolerance * (2.102 - 0.3);
  const auto near = run(study("near", lowest + 0.5 * tol));  // the lowest value lies 0.5 tol outside
  CHECK(near.n_done == 1);
  const auto far = run(study("far", lowest + 3 * tol));
  CHECK(far.n_failed == 1);
  CHECK(far.summary.dump().find("values outside the given Beta bounds") != std::string::npos);
}
