// The worked example of docs/calibration.md as an acceptance test: studies/calibration/granite.json
// (Lac du Bonnet granite, UCS 200 MPa and E 69 GPa, on the 2,000-particle uniform sample) must
// converge within its budget with both targets within 2 %, and its calibrated study must
// reproduce them when run on its own. The uncertainty stage (4 more realizations) is left out here
// to keep the suite short; docs/calibration.md has its numbers. About 1 min on 2 cores.

#include <doctest/doctest.h>

#include <cmath>
#include <fstream>

#include "tests/support.hpp"

using nlohmann::json;

TEST_CASE("calibration: Lac du Bonnet granite's UCS and E are reached within 2 % on 2,000 particles") {
  json study = json::parse(std::ifstream(std::string(RDEA_SOURCE_DIR) + "/studies/calibration/granite.json"));
  const auto dir = rdea::test::fresh_dir("calibration-granite");
  study["calibration"].erase("uncertainty");
  study["model"]["cache_dir"] = (dir / "cache").string();
  study["output"] = {{"dir", (dir / "out").string()}, {"figures", false}};
  rdea::test::write_text(dir / "granite.json", study.dump());
  const auto run = rdea::test::run_rdea("calibrate '" + (dir / "granite.json").string() + "' --no-figures");
  INFO(run.output);
  REQUIRE(run.exit_code == 0);
  const json result = json::parse(rdea::test::read_text(dir / "out/calibration.json"));
  CHECK(result["status"] == "converged");
  CHECK(result["evaluations"]["search"].get<int>() <= study["calibration"]["max_evaluations"].get<int>());
  for (const auto& t : result["best"]["targets"]) {
    CAPTURE(t.dump());
    CHECK(std::abs(t["relative_error"].get<double>()) <= 0.02);
  }
  // The calibrated study on its own gives the calibrated outputs (a deterministic sample).
  json calibrated = json::parse(rdea::test::read_text(dir / "out/calibrated_study.json"));
  calibrated["output"]["dir"] = (dir / "check").string();
  rdea::test::write_text(dir / "calibrated.json", calibrated.dump());
  const auto check = rdea::test::run_rdea("run '" + (dir / "calibrated.json").string() + "' --no-figures --progress none");
  INFO(check.output);
  REQUIRE(check.exit_code == 0);
  const json summary = json::parse(rdea::test::read_text(dir / "check/summary.json"));
  CHECK(std::abs(summary["outputs"]["ucs"]["mean"].get<double>() / 200e6 - 1.0) <= 0.02);
  CHECK(std::abs(summary["outputs"]["young_modulus"]["mean"].get<double>() / 69e9 - 1.0) <= 0.02);
}
