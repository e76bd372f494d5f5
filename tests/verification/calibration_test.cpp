// Calibration (uq/calibration/calibration.*): the optimiser finds known inverses of an analytic model and of
// bar.dynamic, the reported parameter interval covers the truth when the objective is noisy, and a
// calibration killed at any moment resumes to bitwise the uninterrupted result.
#include <doctest/doctest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "apps/components.hpp"
#include "tests/support.hpp"
#include "uq/calibration/calibration.hpp"
#include "uq/statistics/strength_envelope.hpp"
#include "uq/study/study.hpp"

using namespace rdea;
using nlohmann::json;

namespace {

const uq::Registry& registry() {
  static const uq::Registry r = app::make_registry();
  return r;
}

/// y = a + b x1 - 2 x2 with x1 ~ N(1, 2²) and x2 = 1.5: over a sample, mean(y) = a + b x̄1 - 3 and
/// std(y) = b s1, so (a, b) for a target mean and std follow in closed form from x̄1 and s1.
json linear_calibration(const std::filesystem::path& dir, std::uint64_t seed, std::size_t samples, double tolerance) {
  json study = {
      {"name", "linear_calibration"},
      {"seed", seed},
      {"parameters",
       {{"x1", {{"type", "normal"}, {"mean", 1.0}, {"std", 2.0}}}, {"x2", {{"type", "constant"}, {"value", 1.5}}}}},
      {"sampler", {{"type", "mc"}, {"samples", samples}}},
      {"model", {{"type", "analytic.linear"}, {"intercept", 0.5}, {"coefficients", {{"x1", 1.5}, {"x2", -2.0}}}}},
      {"output", {{"dir", dir.string()}, {"figures", false}}},
      {"calibration",
       {{"sample", "realizations"}, {"stop", "point"}, {"parameters",
         {{{"pointer", "/model/intercept"}, {"lower", -10.0}, {"upper", 10.0}},
          {{"pointer", "/model/coefficients/x1"}, {"lower", 0.1}, {"upper", 10.0}, {"scale", "log"}}}},
        {"targets",
         {{{"output", "y"}, {"value", 3.0}, {"tolerance", tolerance}},
          {{"output", "y"}, {"statistic", "std"}, {"value", 5.0}, {"tolerance", tolerance}}}},
        {"method", {{"xtol", 1e-12}}},
        {"max_evaluations", 300}}}};
  return study;
}

uq::CalibrationResult calibrate(const json& document) {
  uq::Study study = uq::build_study(document, registry());
  return uq::run_calibration(study, registry(), uq::CalibrationOptions{});
}

/// evaluations.csv without its last column (wall_s: the only value that differs run to run).
std::string without_wall_time(const std::string& csv) {
  std::string out, line;
  std::istringstream in(csv);
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

double best(const uq::CalibrationResult& r, const std::string& pointer) {
  return r.summary["best"]["parameters"][pointer].get<double>();
}

}  // namespace

TEST_CASE("calibration: the mean and std of an analytic model are matched by the closed-form inverse to 1e-6") {
  const auto dir = test::fresh_dir("calibration-exact");
  const auto result = calibrate(linear_calibration(dir, 7, 50, 1e-10));
  REQUIRE(result.converged);
  CHECK(result.summary["status"] == "converged");
  // x̄1 and s1 of the 50 samples, read back from the first evaluation's outputs at (a0, b0) = start.
  const json first = json::parse(test::read_text(dir / "eval_000" / "summary.json"));
  const json cal = json::parse(test::read_text(dir / "calibration.json"));
  const double a0 = 0.5, b0 = 1.5;  // the study's own values are the start
  const double xbar = (first["outputs"]["y"]["mean"].get<double>() - a0 + 3.0) / b0;
  const double s1 = first["outputs"]["y"]["std"].get<double>() / b0;
  const double b = 5.0 / s1, a = 3.0 - b * xbar + 3.0;
  CHECK(std::abs(best(result, "/model/coefficients/x1") / b - 1.0) < 1e-6);
  CHECK(std::abs(best(result, "/model/intercept") / a - 1.0) < 1e-6);
  CHECK(cal["best"]["targets"][0]["met"].get<bool>());
  // The calibrated study is ready to run and carries the values.
  const json calibrated = json::parse(test::read_text(dir / "calibrated_study.json"));
  CHECK(calibrated["model"]["intercept"].get<double>() == best(result, "/model/intercept"));
  CHECK_FALSE(calibrated.contains("calibration"));
  CHECK(std::filesystem::exists(dir / "evaluations.csv"));
}

TEST_CASE("calibration: targets measured in two runs of the study ('with') are matched together") {
  // Target 1: mean y = 3 as above, a + b x1bar - 3 = 3. Target 2 in a run whose x1 has mean 3
  // (the same normals, so every x1 is 2 larger): a + b (x1bar + 2) - 3 = 7. Together: b = 2 and
  // a = 6 - 2 x1bar, which neither target fixes alone.
  const auto dir = test::fresh_dir("calibration-with");
  json doc = linear_calibration(dir, 7, 50, 1e-10);
  doc["calibration"]["targets"] = {
      {{"output", "y"}, {"value", 3.0}, {"tolerance", 1e-10}},
      {{"output", "y"}, {"value", 7.0}, {"tolerance", 1e-10}, {"with", {{"/parameters/x1/mean", 3.0}}}}};
  const auto result = calibrate(doc);
  REQUIRE(result.converged);
  REQUIRE(std::filesystem::exists(dir / "eval_000" / "run_1" / "results.h5"));
  const json first = json::parse(test::read_text(dir / "eval_000" / "run_0" / "summary.json"));
  const double xbar = (first["outputs"]["y"]["mean"].get<double>() - 0.5 + 3.0) / 1.5;
  CHECK(std::abs(best(result, "/model/coefficients/x1") / 2.0 - 1.0) < 1e-6);
  CHECK(std::abs(best(result, "/model/intercept") / (6.0 - 2.0 * xbar) - 1.0) < 1e-6);

  json calibrated = doc;  // 'with' may not set what the calibration moves, nor name an unknown model
  calibrated["calibration"]["targets"][1]["with"] = {{"/model/intercept", 1.0}};
  CHECK_THROWS_WITH_AS(uq::build_study(calibrated, registry()), doctest::Contains("/calibration/targets/1/with/~1model~1intercept"),
                       std::exception);
  json unknown = doc;
  unknown["calibration"]["targets"][1]["with"] = {{"/model/type", "dem.nothing"}};
  CHECK_THROWS_WITH_AS(uq::build_study(unknown, registry()), doctest::Contains("names no model type"), std::exception);
  json other = doc;  // the output must be the other model's
  other["calibration"]["targets"][1]["with"] = {{"/model/type", "bar.dynamic"}};
  CHECK_THROWS_WITH_AS(uq::build_study(other, registry()), doctest::Contains("no scalar output 'y'"), std::exception);
}

TEST_CASE("calibration: a target run with another model type gets that model's own defaults, not the study's") {
  // dem.ucs measures the study's targets; dem.tension (the second target's 'with') must run with
  // its own stop_fraction 0.3 and ramp, not dem.ucs's resolved 0.6, and without dem.ucs-only keys.
  const auto dir = test::fresh_dir("calibration-tests");
  json doc = {{"name", "two_tests"},
              {"seed", 2},
              {"sampler", {{"type", "mc"}, {"samples", 1}}},
              {"model", {{"type", "dem.ucs"}, {"particles", 400}, {"porosity", 0.45}, {"strain_rate", 4.0},
                         {"damage_zone_bounds", {0.0, 2.0}}, {"cache_dir", (dir / "cache").string()}}},
              {"output", {{"dir", (dir / "out").string()}, {"figures", false}}},
              {"calibration",
               {{"sample", "uniform"}, {"parameters", {{{"pointer", "/model/bond_strength"}, {"lower", 5e6}, {"upper", 50e6}, {"scale", "log"}},
                                {{"pointer", "/model/tan_phi"}, {"lower", 0.3}, {"upper", 3.0}, {"scale", "log"}}}},
                {"targets",
                 {{{"output", "ucs"}, {"value", 10e6}},
                  {{"output", "tensile_strength"}, {"value", 4e6}, {"with", {{"/model/type", "dem.tension"}}}}}},
                {"max_evaluations", 1}}}};
  (void)calibrate(doc);
  const auto header = [&](const std::string& run) {
    std::ifstream in(dir / "out" / "eval_000" / run / "journal.jsonl");
    std::string line;
    std::getline(in, line);
    return json::parse(line)["study"]["model"];
  };
  const json ucs = header("run_0"), tension = header("run_1");
  CHECK(ucs["type"] == "dem.ucs");
  CHECK(ucs["stop_fraction"].get<double>() == 0.6);
  CHECK(tension["type"] == "dem.tension");
  CHECK(tension["stop_fraction"].get<double>() == 0.3);
  CHECK(tension["ramp_strain"].get<double>() == 2e-4);
  CHECK_FALSE(tension.contains("damage_zone_bounds"));
  CHECK(tension["bond_strength"] == ucs["bond_strength"]);  // the calibrated values reach both runs
  CHECK(tension["tan_phi"] == ucs["tan_phi"]);
  CHECK(tension["particles"] == 400);
}

TEST_CASE("calibration: an envelope target fits the mean peaks of its test run once per confining stress") {
  // UCS from dem.ucs and the friction angle and m_i of dem.triaxial at sigma_3 = 0, 0.5 and 1 MPa,
  // one evaluation: the journaled friction angle and m_i are the fits through the three runs'
  // mean peaks (read back from their own summaries), and the two envelope targets share the runs.
  const auto dir = test::fresh_dir("calibration-envelope");
  json doc = {{"name", "envelope"},
              {"seed", 2},
              {"sampler", {{"type", "mc"}, {"samples", 1}}},
              {"model", {{"type", "dem.ucs"}, {"particles", 400}, {"porosity", 0.45}, {"strain_rate", 4.0},
                         {"cache_dir", (dir / "cache").string()}}},
              {"output", {{"dir", (dir / "out").string()}, {"figures", false}}},
              {"calibration",
               {{"sample", "uniform"}, {"parameters", {{{"pointer", "/model/bond_strength"}, {"lower", 5e6}, {"upper", 50e6}, {"scale", "log"}}}},
                {"targets",
                 {{{"output", "ucs"}, {"value", 10e6}},
                  {{"output", "friction_angle"}, {"value", 30.0}, {"confining_stresses", {0.0, 0.5e6, 1e6}},
                   {"with", {{"/model/type", "dem.triaxial"}}}},
                  {{"output", "m_i"}, {"value", 10.0}, {"confining_stresses", {0.0, 0.5e6, 1e6}},
                   {"with", {{"/model/type", "dem.triaxial"}}}}}},
                {"max_evaluations", 1}}}};
  (void)calibrate(doc);
  const auto eval = dir / "out" / "eval_000";
  REQUIRE(std::filesystem::exists(eval / "run_0" / "summary.json"));
  REQUIRE_FALSE(std::filesystem::exists(eval / "run_2"));  // both envelope targets in run_1
  std::vector<double> s3{0.0, 0.5e6, 1e6}, peaks;
  for (int k = 0; k < 3; ++k) {
    const json sk = json::parse(test::read_text(eval / "run_1" / ("s3_" + std::to_string(k)) / "summary.json"));
    peaks.push_back(sk["outputs"]["peak_stress"]["mean"].get<double>());
  }
  CHECK(peaks[0] < peaks[1]);
  CHECK(peaks[1] < peaks[2]);
  std::ifstream in(dir / "out" / "calibration.jsonl");
  std::string line;
  std::getline(in, line);  // the header
  std::getline(in, line);
  const json record = json::parse(line);
  REQUIRE(record["ok"].get<bool>());
  const auto mc = uq::fit_mohr_coulomb(s3, peaks);
  const auto hb = uq::fit_hoek_brown(s3, peaks, peaks[0]);
  CHECK(record["y"][1].get<double>() == mc.friction_angle);
  CHECK(record["y"][2].get<double>() == hb.mi);

  // Bad envelope targets name their JSON path.
  json bad = doc;
  bad["calibration"]["targets"][1]["output"] = "ucs";
  CHECK_THROWS_WITH_AS(uq::build_study(bad, registry()), doctest::Contains("/calibration/targets/1/output"), std::exception);
  bad = doc;
  bad["calibration"]["targets"][1]["with"] = json::object();  // dem.ucs takes no confining stress
  CHECK_THROWS_WITH_AS(uq::build_study(bad, registry()), doctest::Contains("/calibration/targets/1/confining_stresses"),
                       std::exception);
  bad = doc;
  bad["calibration"]["targets"][1]["confining_stresses"] = {1e6, 1e6};
  CHECK_THROWS_WITH_AS(uq::build_study(bad, registry()), doctest::Contains("at least two values"), std::exception);
  bad = doc;
  bad["calibration"]["targets"][2]["confining_stresses"] = {0.0};
  CHECK_THROWS_WITH_AS(uq::build_study(bad, registry()), doctest::Contains("at least two values"), std::exception);
  bad = doc;
  bad["calibration"]["targets"][1]["statistic"] = "std";
  CHECK_THROWS_WITH_AS(uq::build_study(bad, registry()), doctest::Contains("/calibration/targets/1/statistic"), std::exception);
}

TEST_CASE("calibration: bar.dynamic's segment modulus is found from the bar's effective modulus") {
  // A uniform bar pulled quasi-statically: E_eff = E (docs/theory.md, the 1-D dynamic bar; within
  // 0.2 % at this loading), so the calibrated modulus for E_eff = 5 GPa is 5 GPa to that accuracy.
  const auto dir = test::fresh_dir("calibration-bar");
  json doc = {{"name", "bar_calibration"},
              {"seed", 1},
              {"sampler", {{"type", "mc"}, {"samples", 1}}},
              {"model",
               {{"type", "bar.dynamic"}, {"segments", 20}, {"strain_rate", 0.01}, {"ramp_time", 0.01}, {"viscosity", 3e5},
                {"max_strain", 0.001}, {"failure", false}, {"rtol", 1e-6}}},
              {"output", {{"dir", dir.string()}, {"figures", false}}},
              {"calibration",
               {{"sample", "uniform"}, {"parameters", {{{"pointer", "/model/modulus"}, {"lower", 1e9}, {"upper", 2e10}, {"scale", "log"}}}},
                {"targets", {{{"output", "effective_modulus"}, {"value", 5e9}, {"tolerance", 1e-4}}}},
                {"max_evaluations", 40}}}};
  const auto result = calibrate(doc);
  REQUIRE(result.converged);
  CHECK(std::abs(best(result, "/model/modulus") / 5e9 - 1.0) < 2e-3);
  CHECK(result.summary["evaluations"]["search"].get<int>() <= 40);
}

TEST_CASE("calibration: with a noisy objective the reported 95 % interval covers the truth") {
  // Each evaluation's mean and std come from 40 samples, so the calibrated (a, b) scatter around
  // the population's inverse: mean = a + b - 3 = 3 and std = 2 b = 5, i.e. a = 3.5, b = 2.5.
  // Replicates redraw the samples (/seed); their scatter through the inverse Jacobian is the
  // interval. Over 20 independent calibrations a 95 % interval misses the truth in 1 on average;
  // 16 or more covering has probability 0.997 if the intervals are right.
  int covered_a = 0, covered_b = 0;
  for (std::uint64_t seed = 100; seed < 120; ++seed) {
    CAPTURE(seed);
    const auto dir = test::fresh_dir("calibration-noisy-" + std::to_string(seed));
    json doc = linear_calibration(dir, seed, 40, 1e-6);
    json replicates = json::array();
    for (int r = 1; r <= 4; ++r) replicates.push_back({{"/seed", seed * 1000 + r}});
    doc["calibration"]["uncertainty"] = {{"replicates", replicates}};
    const auto result = calibrate(doc);
    REQUIRE(result.converged);
    const json& u = result.summary["uncertainty"]["parameters"];
    const auto covers = [&](const char* p, double truth) {
      return u[p]["lower_95"].get<double>() <= truth && truth <= u[p]["upper_95"].get<double>();
    };
    covered_a += covers("/model/intercept", 3.5) ? 1 : 0;
    covered_b += covers("/model/coefficients/x1", 2.5) ? 1 : 0;
    CHECK(u["/model/intercept"]["std"].get<double>() > 0);
  }
  CHECK(covered_a >= 16);
  CHECK(covered_b >= 16);
}

TEST_CASE("calibration: killed during any evaluation, --resume gives bitwise the uninterrupted calibration") {
  const auto dir = test::fresh_dir("calibration-kill");
  const auto make = [&](const std::string& name) {
    json doc = linear_calibration(dir / name, 7, 40, 1e-6);
    doc["model"]["cost_s"] = 0.001;  // 40 samples: ~20 ms per evaluation on 2 threads
    doc["calibration"]["uncertainty"] = {{"replicates", {{{"/seed", 8}}, {{"/seed", 9}}}}};
    test::write_text(dir / (name + ".json"), doc.dump());
    return dir / (name + ".json");
  };
  const auto reference = test::run_rdea("calibrate '" + make("reference").string() + "' --no-figures");
  INFO(reference.output);
  REQUIRE(reference.exit_code == 0);
  const std::string expected = without_wall_time(test::read_text(dir / "reference" / "evaluations.csv"));
  const json expected_summary = json::parse(test::read_text(dir / "reference" / "calibration.json"));
  const std::size_t total = expected_summary["evaluations"]["total"].get<std::size_t>();
  REQUIRE(total > 10);
  // Kill after k journaled evaluations (progress, not time), k over the whole run, then resume.
  for (const std::size_t k : {std::size_t{0}, std::size_t{3}, total / 2, total - 2}) {
    CAPTURE(k);
    const std::string name = "killed" + std::to_string(k);
    const auto study = make(name);
    const pid_t pid = test::start_rdea({"calibrate", study.string(), "--no-figures"});
    REQUIRE(pid >= 0);
    const auto journal = dir / name / "calibration.jsonl";
    while (test::still_running(pid)) {  // lines of the journal beyond its header
      std::ifstream in(journal);
      std::size_t lines = 0;
      std::string line;
      while (std::getline(in, line)) lines += in.eof() ? 0 : 1;
      if (lines >= k + 1) break;
      ::usleep(500);
    }
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (!WIFSIGNALED(status)) continue;  // it had finished: nothing to resume
    const auto resumed = test::run_rdea("calibrate '" + study.string() + "' --resume --no-figures");
    INFO(resumed.output);
    REQUIRE(resumed.exit_code == 0);
    CHECK(without_wall_time(test::read_text(dir / name / "evaluations.csv")) == expected);
    const json summary = json::parse(test::read_text(dir / name / "calibration.json"));
    CHECK(summary["best"] == expected_summary["best"]);
    CHECK(summary["uncertainty"] == expected_summary["uncertainty"]);
  }
}

TEST_CASE("calibration: a second calibrate into the same directory is refused, and run refuses a calibration") {
  const auto dir = test::fresh_dir("calibration-cli");
  test::write_text(dir / "c.json", linear_calibration(dir / "out", 7, 10, 1e-3).dump());
  const auto file = (dir / "c.json").string();
  REQUIRE(test::run_rdea("calibrate '" + file + "' --no-figures").exit_code == 0);
  const auto again = test::run_rdea("calibrate '" + file + "' --no-figures");
  CHECK(again.exit_code == 2);
  CHECK(again.output.find("already holds a calibration") != std::string::npos);
  const auto run = test::run_rdea("run '" + file + "' --no-figures");
  CHECK(run.exit_code == 2);
  CHECK(run.output.find("rdea calibrate") != std::string::npos);
  const auto validate = test::run_rdea("validate '" + file + "'");
  CHECK(validate.exit_code == 0);
  CHECK(validate.output.find("calibration of 2 parameters to 2 targets") != std::string::npos);
}

TEST_CASE("calibration: targets that cannot be met together are diagnosed: which blocks, or which bound") {
  // y = a + b x1 - 3 over the sample: mean(y) = a + b x̄1 - 3, std(y) = b s1 (closed forms above).
  const auto dir = test::fresh_dir("calibration-diagnosis");
  const auto summary_of = [](const uq::CalibrationResult& r) { return r.summary; };
  SUBCASE("a target no free parameter moves: the std, with only the intercept free") {
    json doc = linear_calibration(dir / "std", 7, 50, 1e-3);
    doc["calibration"]["parameters"] = {{{"pointer", "/model/intercept"}, {"lower", -10.0}, {"upper", 10.0}}};
    const auto s = summary_of(calibrate(doc));
    REQUIRE(s.contains("diagnosis"));
    CAPTURE(s["diagnosis"].dump());
    CHECK(s["diagnosis"]["kind"] == "conflict");
    CHECK(s["diagnosis"]["blocking"] == json::array({"y.std"}));
    CHECK(s["diagnosis"]["message"].get<std::string>().find("y.std cannot be met even alone") != std::string::npos);
  }
  SUBCASE("two targets one parameter cannot meet together: either blocks the other") {
    // Only b free: the mean wants b = 5.5 / x̄1, the std b = 5 / s1 (x̄1 and s1 of this sample differ
    // in ratio from 5.5 / 5 by far more than the 0.1 % tolerances).
    json doc = linear_calibration(dir / "both", 7, 50, 1e-3);
    doc["calibration"]["parameters"] = {
        {{"pointer", "/model/coefficients/x1"}, {"lower", 0.1}, {"upper", 10.0}, {"scale", "log"}}};
    const auto s = summary_of(calibrate(doc));
    REQUIRE(s.contains("diagnosis"));
    CAPTURE(s["diagnosis"].dump());
    CHECK(s["diagnosis"]["kind"] == "conflict");
    CHECK(s["diagnosis"]["blocking"] == json::array({"y", "y.std"}));
    CHECK(s["diagnosis"]["message"].get<std::string>().find("without y or y.std the others could be met") != std::string::npos);
  }
  SUBCASE("a bound in the way: the intercept's upper bound below the value the mean needs") {
    json doc = linear_calibration(dir / "bound", 7, 50, 1e-3);
    doc["calibration"]["parameters"] = {{{"pointer", "/model/intercept"}, {"lower", -10.0}, {"upper", 2.0}}};
    // A relative miss, linear in the intercept: the linear model is exact (a log miss is not).
    doc["calibration"]["targets"] = {{{"output", "y"}, {"value", 3.0}, {"tolerance", 1e-3}, {"error", "relative"}}};
    const auto result = calibrate(doc);
    const auto s = summary_of(result);
    REQUIRE(s.contains("diagnosis"));
    CAPTURE(s["diagnosis"].dump());
    CHECK(s["diagnosis"]["kind"] == "bounds");
    const json first = json::parse(test::read_text(dir / "bound" / "eval_000" / "summary.json"));
    const double xbar = (first["outputs"]["y"]["mean"].get<double>() - 0.5 + 3.0) / 1.5;
    const double needed = 6.0 - 1.5 * xbar;  // mean(y) = 3; the model is linear, so the fit is exact
    REQUIRE(needed > 2.0);
    // Somewhere the mean is met to its tolerance: a within 1e-3 × 3 of `needed` (y's slope in a is 1).
    CHECK(std::abs(s["diagnosis"]["at"]["/model/intercept"].get<double>() - needed) <= 3e-3 + 1e-9);
    CHECK(s["diagnosis"]["message"].get<std::string>().find("/model/intercept above its upper bound 2") != std::string::npos);
  }
  SUBCASE("met: no diagnosis") {
    const auto s = summary_of(calibrate(linear_calibration(dir / "met", 7, 50, 1e-6)));
    CHECK(s["converged"].get<bool>());
    CHECK_FALSE(s.contains("diagnosis"));
  }
}
