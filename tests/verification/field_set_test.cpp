#include <doctest/doctest.h>

#include <cmath>

#include "tests/field_support.hpp"
#include "tests/support.hpp"
#include "uq/store/hdf5_file.hpp"
#include "uq/run/runner.hpp"

using namespace rdea;
using nlohmann::json;

namespace {
json probe_study(const std::filesystem::path& out, std::size_t samples) {
  return {{"name", "probe"},
          {"seed", 2027},
          {"sampler", {{"type", "mc"}, {"samples", samples}}},
          {"model", {{"type", "fields.probe"}, {"lower", {0, 0, 0}}, {"upper", {0.03, 0.03, 0.06}}, {"n", {4, 4, 8}}}},
          {"output", {{"dir", out.string()}, {"figures", false}}}};
}
uq::RunResult run(const json& j) {
  uq::Study study = uq::build_study(j, test::registry());
  return uq::run_study(study, uq::RunOptions::quiet());
}
}  // namespace

TEST_CASE("cross-correlated fields: the correlation matrix is recovered within sampling error") {
  const auto dir = test::fresh_dir("cross");
  json study = probe_study(dir / "out", 3000);
  const json se = {{"type", "squared_exponential"}, {"theta", 0.01}};
  study["fields"] = {{"E", {{"kernel", se}, {"generator", {{"type", "cholesky"}}}}},
                     {"c", {{"kernel", se}, {"generator", {{"type", "cholesky"}}}}},
                     {"mu", {{"kernel", se}, {"generator", {{"type", "cholesky"}}}}}};
  study["field_correlations"] = {{{"fields", {"E", "c", "mu"}}, {"matrix", {{1, 0.6, -0.3}, {0.6, 1, 0.2}, {-0.3, 0.2, 1}}}}};
  const auto r = run(study);
  REQUIRE(r.n_done == 3000);
  uq::Hdf5File f(dir / "out/results.h5", uq::Hdf5File::Mode::read_only);
  const auto e = f.read_doubles("/outputs/E_first"), c = f.read_doubles("/outputs/c_first"),
             mu = f.read_doubles("/outputs/mu_first");
  auto corr = [](const std::vector<double>& a, const std::vector<double>& b) {
    double sa = 0, sb = 0, sab = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      sa += a[i] * a[i];
      sb += b[i] * b[i];
      sab += a[i] * b[i];
    }
    return sab / std::sqrt(sa * sb);  // means are 0 by construction
  };
  // sd of a sample correlation ≈ (1 − ρ²)/√R.
  const double n = 3000;
  CHECK(std::abs(corr(e, c) - 0.6) < 4 * (1 - 0.36) / std::sqrt(n));
  CHECK(std::abs(corr(e, mu) + 0.3) < 4 * (1 - 0.09) / std::sqrt(n));
  CHECK(std::abs(corr(c, mu) - 0.2) < 4 * (1 - 0.04) / std::sqrt(n));
}

TEST_CASE("fields.probe through the pipeline: Beta marginal of the paper, bounds and moments at a point") {
  const auto dir = test::fresh_dir("probe-beta");
  json study = probe_study(dir / "out", 2000);
  study["fields"] = {{"alpha",
                      {{"kernel", {{"type", "squared_exponential"}, {"theta", 0.01}}},
                       {"generator", {{"type", "mlem"}, {"coarse_points", 40}}},
                       {"marginal", {{"type", "beta"}, {"a", 1.86}, {"b", 3.78}, {"mean", 1.0}, {"cov", 0.3}}}}}};
  const auto r = run(study);
  REQUIRE(r.n_done == 2000);
  const auto& first = r.summary["outputs"]["alpha_first"];
  CHECK(std::abs(first["mean"].get<double>() - 1.0) < 4 * 0.3 / std::sqrt(2000.0));
  CHECK(std::abs(first["std"].get<double>() - 0.3) < 4 * 0.3 / std::sqrt(2 * 2000.0) * 1.5);  // kurtosis allowance
  CHECK(r.summary["outputs"]["alpha_min"]["min"].get<double>() >= 0.4577);
  CHECK(r.summary["outputs"]["alpha_max"]["max"].get<double>() <= 2.1021);
  CHECK(r.summary["field_setup"]["alpha.coarse_points"] == 40);
}

TEST_CASE("fields: a white-noise kernel and a constant marginal skip generation — generator errors name the field") {
  const auto dir = test::fresh_dir("probe-skip");
  json study = probe_study(dir / "a", 3);
  study["fields"] = {{"alpha", {{"kernel", {{"type", "exponential"}, {"theta", 0.0}}}}},
                     {"uniform_sample", {{"kernel", {{"type", "exponential"}, {"theta", 0.01}}},
                                         {"marginal", {{"type", "constant"}, {"value", 1.0}}}}}};
  const auto r = run(study);
  CHECK(r.summary["field_setup"]["alpha.white_noise"] == 1.0);
  CHECK(r.summary["field_setup"]["uniform_sample.constant"] == 1.0);
  CHECK(r.summary["outputs"]["uniform_sample_std"]["max"] == 0.0);
  CHECK(r.summary["outputs"]["uniform_sample_mean"]["mean"] == 1.0);

  json bad = probe_study(dir / "b", 3);
  bad["fields"] = {{"alpha", {{"kernel", {{"type", "exponential"}, {"theta", 0.01}}}, {"generator", {{"type", "kronecker"}}}}}};
  try {
    run(bad);
    FAIL("expected an InputError");
  } catch (const uq::InputError& e) {
    CHECK(e.issues()[0].path == "/fields/alpha/generator");
    CHECK(e.issues()[0].message.find("separable") != std::string::npos);
  }
  // Rejected before anything was written: the corrected study can use the same directory.
  CHECK_FALSE(std::filesystem::exists(dir / "b" / "journal.jsonl"));
}

TEST_CASE("fields: fft with a kernel rough at 0 is valid but warned about, in the study and its summary") {
  // Its trilinear interpolation over-correlates the exponential kernel by up to +0.10 at 12 nodes
  // per theta (docs/theory.md); the squared exponential, smooth at 0, gets no warning.
  const auto dir = test::fresh_dir("fft-warning");
  const auto with = [&](const json& kernel, const std::string& name) {
    json study = probe_study(dir / name, 4);
    study["fields"] = {{"g", {{"kernel", kernel}, {"generator", {{"type", "fft"}}},
                              {"marginal", {{"type", "normal"}, {"mean", 0.0}, {"std", 1.0}}}}}};
    return study;
  };
  const json rough = with({{"type", "exponential"}, {"theta", 0.01}}, "rough");
  const uq::Study warned = uq::build_study(rough, test::registry());
  REQUIRE(warned.warnings.size() == 1);
  CHECK(warned.warnings[0].rfind("/fields/g/generator: fft with the exponential kernel", 0) == 0);
  CHECK(uq::build_study(with({{"type", "matern"}, {"theta", 0.01}, {"nu", 1.5}}, "m"), test::registry()).warnings.size() == 1);
  CHECK(uq::build_study(with({{"type", "matern"}, {"theta", 0.01}, {"nu", 2.5}}, "m2"), test::registry()).warnings.empty());
  CHECK(uq::build_study(with({{"type", "squared_exponential"}, {"theta", 0.01}}, "smooth"), test::registry()).warnings.empty());
  const auto r = run(rough);
  REQUIRE(r.summary.contains("warnings"));
  CHECK(r.summary["warnings"][0] == warned.warnings[0]);
}
