// Issue 43 item 2: failed samples never bias an estimate silently, and an estimate the samples do
// not measure is not shown as known exactly — multi-fidelity levels that lose samples, calibration
// targets computed on the survivors, calibration parameters no target depends on, and degenerate
// or implausible control variates (docs/reliability.md "Estimates from failed samples").
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "apps/components.hpp"
#include "tests/support.hpp"
#include "uq/calibration/calibration.hpp"
#include "uq/multifidelity/multifidelity.hpp"
#include "uq/run/runner.hpp"
#include "uq/study/study.hpp"

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

const rdea::uq::Registry& be_registry() {
  static const rdea::uq::Registry r = rdea::app::make_registry();
  return r;
}

rdea::uq::RunResult be_run(const json& doc) {
  rdea::uq::Study study = rdea::uq::build_study(doc, be_registry());
  return rdea::uq::run_study(study, rdea::uq::RunOptions::quiet());
}

/// y = x1 + 0.5 x2 at the finest level (mean exactly 2.0), y = x1 at the coarse one, whose samples
/// fail where x1 > 1 (half of them, on the germs of the larger values).
json mf_study(const fs::path& out, const std::string& estimator) {
  return {{"name", "mf_lost"},
          {"seed", 7},
          {"sampler", {{"type", "mc"}, {"samples", 1}}},
          {"parameters", {{"x1", {{"type", "normal"}, {"mean", 1.0}, {"std", 1.0}}},
                          {"x2", {{"type", "normal"}, {"mean", 2.0}, {"std", 1.0}}}}},
          {"model", {{"type", "analytic.linear"}, {"coefficients", {{"x1", 1.0}, {"x2", 0.5}}}}},
          {"multifidelity",
           {{"estimator", estimator},
            {"pilot_samples", 40},
            {"levels", {{{"set", {{"/model/coefficients", {{"x1", 1.0}, {"x2", 0.0}}}, {"/model/fail_above", 1.0}}},
                         {"cost_s", 0.01}},
                        {{"set", json::object()}, {"cost_s", 1.0}}}},
            {"target", {{"output", "y"}, {"equivalent_samples", 200}}}}},
          {"execution", {{"samples_at_once", 1}}},
          {"output", {{"dir", out.string()}, {"figures", false}}}};
}

std::vector<std::string> be_lines(const fs::path& path) {
  std::vector<std::string> lines;
  std::istringstream in(rdea::test::read_text(path));
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

rdea::uq::MultifidelityResult mf_go(const json& doc) {
  const rdea::uq::Study base = rdea::uq::build_study(doc, be_registry());
  const rdea::uq::Multifidelity mf = rdea::uq::expand_multifidelity(base.resolved, be_registry(), {});
  return rdea::uq::run_multifidelity(mf, be_registry(), rdea::uq::RunOptions::quiet());
}

}  // namespace

TEST_CASE("multi-fidelity: a level that loses half its samples has its estimate refused, naming the run and its losses") {
  // Before: MFMC 1.520 ± 0.026 and MLMC 1.555 ± 0.031 for a mean of exactly 2.0, exit 0, nothing said.
  for (const std::string estimator : {"mfmc", "mlmc"}) {
    CAPTURE(estimator);
    const auto dir = rdea::test::fresh_dir("mf-lost-" + estimator);
    const auto r = mf_go(mf_study(dir / "out", estimator));
    const json& y = r.summary["outputs"]["y"];
    CAPTURE(y.dump());
    REQUIRE(y.contains("error"));
    CHECK(y["error"].get<std::string>().find("refused: run level_0 (level 0) lost") != std::string::npos);
    CHECK(y["error"].get<std::string>().find("above max_failed_share 0.05") != std::string::npos);
    CHECK_FALSE(y.contains("mean"));
    std::size_t lost = 0, of = 0;
    for (const auto& l : y["lost"]) {
      if (l["run"] == "level_0") {
        lost = l["lost"].get<std::size_t>();
        of = l["of"].get<std::size_t>();
      }
    }
    CHECK(of >= 40);
    CHECK(lost > of / 4);  // P(x1 > 1) = 1/2
    CHECK(r.summary["allocation"].contains("pilot_warning"));

    // Allowed explicitly: the estimate is given, and says what each run lost.
    const auto dir2 = rdea::test::fresh_dir("mf-lost-allowed-" + estimator);
    json doc = mf_study(dir2 / "out", estimator);
    doc["multifidelity"]["max_failed_share"] = 0.9;
    const auto allowed = mf_go(doc);
    const json& e = allowed.summary["outputs"]["y"];
    CHECK(e.contains("mean"));
    REQUIRE(e.contains("lost"));
    bool listed = false;
    for (const auto& l : e["lost"]) listed = listed || (l["run"] == "level_0" && l["lost"].get<std::size_t>() > 0);
    CHECK(listed);
  }
}

TEST_CASE("multi-fidelity: `rdea run` prints the refusal and what each run lost in its table") {
  const auto dir = rdea::test::fresh_dir("mf-lost-cli");
  rdea::test::write_text(dir / "mf.json", mf_study(dir / "out", "mfmc").dump());
  const auto r = rdea::test::run_rdea("run '" + (dir / "mf.json").string() + "' --progress none --no-figures");
  CAPTURE(r.output);
  CHECK(r.output.find("refused: run level_0 (level 0) lost") != std::string::npos);
  CHECK(r.output.find("lost to failed samples: level_0 ") != std::string::npos);
  CHECK(r.output.find("warning: the sample counts come from a pilot whose run level_0") != std::string::npos);
}

TEST_CASE("calibration: a target computed on the survivors of many failures is never met") {
  // y = intercept + 1.5 x1 − 2 x2 fails above 0; the survivors' mean is far below the true one, so
  // a search over the survivors reached "converged" with most samples failed (issue 43: 19 of 20).
  const auto dir = rdea::test::fresh_dir("cal-survivors");
  json study = rdea::test::linear_study(20, dir / "out", 3);
  study["model"]["fail_above"] = 0.0;
  study["calibration"] = {{"sample", "realizations"}, {"stop", "point"}, {"parameters", {{{"pointer", "/model/intercept"}, {"lower", -10.0}, {"upper", 10.0}}}},
                          {"targets", {{{"output", "y"}, {"value", -1.0}, {"tolerance", 0.05}}}},
                          {"max_evaluations", 30}};
  rdea::test::write_text(dir / "cal.json", study.dump());
  const auto r = rdea::test::run_rdea("calibrate '" + (dir / "cal.json").string() + "' --progress none --no-figures");
  CAPTURE(r.output);
  REQUIRE(r.exit_code == 0);
  const json summary = json::parse(rdea::test::read_text(dir / "out/calibration.json"));
  // Every evaluation that counts as ok had at least 90 % of its samples; some were refused.
  std::size_t refused = 0;
  bool best_ok = false;
  for (const auto& line : be_lines(dir / "out/calibration.jsonl")) {
    const json j = json::parse(line);
    if (!j.contains("k")) continue;
    REQUIRE(j.contains("used"));
    const double used = j["used"][0].get<double>(), evaluated = j["evaluated"][0].get<double>();
    if (j["ok"].get<bool>()) CHECK(used >= 0.9 * evaluated);
    if (j["error"].get<std::string>().find("below min_sample_share 0.9") != std::string::npos) ++refused;
    if (j["k"] == summary["best"]["evaluation"]) best_ok = j["ok"].get<bool>();
  }
  CHECK(refused > 0);
  const json& target = summary["best"]["targets"][0];
  REQUIRE(target.contains("samples_used"));
  if (target["met"].get<bool>()) {
    CHECK(best_ok);
    CHECK(target["samples_used"].get<double>() >= 0.9 * target["samples_evaluated"].get<double>());
  }
  CHECK(summary["converged"].get<bool>() == target["met"].get<bool>());
}

TEST_CASE("calibration: a parameter no target depends on has an unbounded interval and a warning, not a zero-width one") {
  // fail_above far above every y changes nothing: before, its interval was [x, x] ("known exactly").
  const auto dir = rdea::test::fresh_dir("cal-unidentified");
  json study = rdea::test::linear_study(20, dir / "out", 4);
  study["model"]["fail_above"] = 1e9;
  study["calibration"] = {{"sample", "realizations"}, {"stop", "point"}, 
      {"parameters",
       {{{"pointer", "/model/intercept"}, {"lower", -10.0}, {"upper", 10.0}},
        {{"pointer", "/model/fail_above"}, {"lower", 1e8}, {"upper", 1e10}, {"scale", "log"}}}},
      {"targets", {{{"output", "y"}, {"value", 3.0}, {"tolerance", 0.01}}}},
      {"max_evaluations", 40},
      {"uncertainty", {{"replicates", {{{"/seed", 11}}, {{"/seed", 12}}, {{"/seed", 13}}}}}}};
  rdea::test::write_text(dir / "cal.json", study.dump());
  const auto r = rdea::test::run_rdea("calibrate '" + (dir / "cal.json").string() + "' --progress none --no-figures");
  CAPTURE(r.output);
  REQUIRE(r.exit_code == 0);
  const json summary = json::parse(rdea::test::read_text(dir / "out/calibration.json"));
  const json& params = summary["uncertainty"]["parameters"];
  CAPTURE(params.dump());
  CHECK_FALSE(params["/model/fail_above"]["identified"].get<bool>());
  CHECK(params["/model/fail_above"]["lower_95"].is_null());
  CHECK(params["/model/fail_above"]["upper_95"].is_null());
  CHECK(params["/model/fail_above"]["warning"].get<std::string>().find("no target depends on it") != std::string::npos);
  CHECK(params["/model/intercept"]["identified"].get<bool>());
  CHECK(params["/model/intercept"]["upper_95"].get<double>() > params["/model/intercept"]["lower_95"].get<double>());
  CHECK(r.output.find("/model/fail_above is not identified by the targets") != std::string::npos);
  CHECK(r.output.find("NOT identified") != std::string::npos);
}

TEST_CASE("control variate: a control that is the output itself is flagged degenerate, and /convergence does not stop on it") {
  // Before: the statistic returned the typed control_mean with a zero-width interval, and
  // /convergence stopped the study at its first check (20 samples) as converged.
  const auto dir = rdea::test::fresh_dir("cv-degenerate");
  json study = rdea::test::linear_study(200, dir / "out", 5);
  study["statistics"] = json::array({{{"type", "control_variate"}, {"outputs", {"y"}}, {"control", "y"}, {"control_mean", 7.0}}});
  study["convergence"] = {{"targets", {{{"output", "y"}, {"half_width", 0.05}, {"relative", false}, {"control", "y"},
                                        {"control_mean", -1.0}}}},
                          {"min_samples", 20},
                          {"batch", 20}};
  const auto r = be_run(study);
  CHECK_FALSE(r.converged);
  CHECK(r.n_done == 200);  // the plain mean's interval (≈ ±0.5 at 200 samples) never reaches 0.05
  const json& last = r.summary["convergence"]["trace"].back()["targets"][0];
  CHECK(last["degenerate"].get<bool>());
  CHECK(last["half_width"].get<double>() > 0.1);
  const json& cv = r.summary["relations"]["control_variate_y"]["outputs"]["y"];
  CAPTURE(cv.dump());
  CHECK(cv["degenerate"].get<bool>());
  CHECK(cv["estimate"].get<double>() == doctest::Approx(cv["plain_mean"].get<double>()));
  CHECK(cv["estimate"].get<double>() != doctest::Approx(7.0));
  CHECK(cv["ci"][1].get<double>() - cv["ci"][0].get<double>() > 0.1);
  CHECK(cv["warning"].get<std::string>().find("degenerate") != std::string::npos);
}

TEST_CASE("control variate: a control_mean 200 standard errors from the control's sample mean is warned in the summary "
          "and the table, the right one is not") {
  const auto dir = rdea::test::fresh_dir("cv-implausible");
  const auto with_mean = [&](const std::string& name, double control_mean) {
    json study = rdea::test::linear_study(100, dir / name, 6);
    study["statistics"] =
        json::array({{{"type", "control_variate"}, {"outputs", {"y"}}, {"control", "x1"}, {"control_mean", control_mean}}});
    return study;
  };
  // x1 ~ N(1, 2²): its standard error over 100 samples is 0.2, so 41 is 200 of them away.
  rdea::test::write_text(dir / "far.json", with_mean("far", 41.0).dump());
  const auto far = rdea::test::run_rdea("run '" + (dir / "far.json").string() + "' --progress none --no-figures");
  CAPTURE(far.output);
  CHECK(far.exit_code == 0);
  const json summary = json::parse(rdea::test::read_text(dir / "far/summary.json"));
  const json& cv = summary["relations"]["control_variate_x1"]["outputs"]["y"];
  CHECK(std::abs(cv["control_z"].get<double>()) > 150);
  CHECK(cv["warning"].get<std::string>().find("control_mean 41 is") != std::string::npos);
  CHECK(far.output.find("warning: control_variate_x1 of 'y': control_mean 41 is") != std::string::npos);
  const auto right = be_run(with_mean("right", 1.0));
  CHECK_FALSE(right.summary["relations"]["control_variate_x1"]["outputs"]["y"].contains("warning"));
}
