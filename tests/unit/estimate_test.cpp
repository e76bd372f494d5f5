// rdea run --estimate: the cost model's arithmetic, the cost probe of a study, and the comparison
// a later run makes with the kept prediction.
#include <doctest/doctest.h>

#include <fstream>

#include <unistd.h>

#include "apps/components.hpp"
#include "tests/support.hpp"
#include "uq/run/estimate.hpp"
#include "uq/run/runner.hpp"

using namespace rdea;
using nlohmann::json;

TEST_CASE("estimate: wall time is rounds of samples at once, memory the scenes in flight, kept records and one curve") {
  uq::StudyEstimate e;
  e.samples = 5;
  e.parallel.samples_at_once = 2;
  e.seconds_per_sample = 10.0;
  e.probe_rss_mb = 100.0;
  e.record_mb = 0.5;
  e.largest_series_mb = 0.2;
  CHECK(e.wall_s() == doctest::Approx(30.0));  // 3 rounds: 2 + 2 + 1
  CHECK(e.wall_s_for(4) == doctest::Approx(20.0));
  CHECK(e.wall_s_for(0) == 0.0);
  // Curves wait in series.bin and results.h5 is written a row at a time: one curve is held.
  CHECK(e.memory_mb() == doctest::Approx(100.0 + 5 * 0.5 + 0.2));
  CHECK(e.memory_mb_for(2) == doctest::Approx(100.0 + 2 * 0.5 + 0.2));
  e.name = "x";
  e.method = "m";
  e.parallel.cores = 2;
  const uq::StudyEstimate back = uq::StudyEstimate::from_json(e.to_json());
  CHECK(back.wall_s() == doctest::Approx(e.wall_s()));
  CHECK(back.memory_mb() == doctest::Approx(e.memory_mb()));
  CHECK(uq::format_duration(12.34) == "12.3 s");
  CHECK(uq::format_duration(185) == "3 min 05 s");
  CHECK(uq::format_duration(3599.9) == "1 h 00 min");
  CHECK(uq::format_duration(7385) == "2 h 03 min");
}

TEST_CASE("estimate: a study is probed on as many samples as it runs at once, and its run compares") {
  static const auto registry = app::make_registry();
  const auto dir = test::fresh_dir("estimate");
  json s = test::linear_study(50, dir / "out");
  s["execution"] = {{"samples_at_once", 2}};
  uq::Study study = uq::build_study(s, registry);
  const uq::StudyEstimate e = uq::estimate_study(study);
  CHECK(e.samples == 50);
  CHECK(e.probed == 2);
  CHECK(e.parallel.samples_at_once == 2);
  CHECK(e.seconds_per_sample >= 0.0);
  // Kept per sample: 8 bytes per scalar output and diagnostic (the linear model has one scalar,
  // y, and no diagnostics; its curve goes to series.bin) plus the record's bookkeeping.
  CHECK(e.record_mb == doctest::Approx((8.0 * 1 + uq::kRecordOverheadBytes) / (1024.0 * 1024.0)));
  CHECK(e.probe_rss_mb > 1.0);
  // A cheap model: after the probed sample, pilot samples through the runner's path (the
  // journal's lines are most of such a sample's cost), into a scratch directory that is gone after.
  CHECK(e.method.starts_with("one full evaluation; then 48 pilot samples"));
  CHECK(e.detail["pilot_samples"].get<std::size_t>() == 48);
  CHECK(e.seconds_per_sample == doctest::Approx(2 * e.detail["pilot_seconds_per_sample"].get<double>()));
  CHECK(!std::filesystem::exists(std::filesystem::temp_directory_path() / ("rdea-estimate-" + std::to_string(::getpid()))));
  // Nothing of the study was run into its directory.
  CHECK(!std::filesystem::exists(dir / "out" / "journal.jsonl"));

  // Kept, then compared by the run.
  std::filesystem::create_directories(dir / "out");
  std::ofstream(uq::estimate_path(dir / "out")) << e.to_json().dump();
  uq::Study again = uq::build_study(s, registry);
  const uq::RunResult r = uq::run_study(again, uq::RunOptions::quiet());
  REQUIRE(r.summary.contains("estimate"));
  const json& c = r.summary["estimate"];
  CHECK(c["samples_evaluated"].get<std::size_t>() == 50);
  CHECK(c["predicted_wall_s"].get<double>() == doctest::Approx(e.wall_s()));
  CHECK(c["actual_wall_s"].get<double>() == doctest::Approx(r.wall_s));
  CHECK(c["peak_rss_mb"].get<double>() > 1.0);
  // Without a kept estimate there is no comparison.
  const auto plain = test::fresh_dir("estimate-none");
  uq::Study other = uq::build_study(test::linear_study(5, plain / "out"), registry);
  CHECK(!uq::run_study(other, uq::RunOptions::quiet()).summary.contains("estimate"));
}

TEST_CASE("estimate: a failing cost probe is an error naming the sample") {
  static const auto registry = app::make_registry();
  const auto dir = test::fresh_dir("estimate-fail");
  json s = test::linear_study(10, dir / "out");
  s["model"]["fail_above"] = -1e9;  // every sample fails
  uq::Study study = uq::build_study(s, registry);
  CHECK_THROWS_WITH(uq::estimate_study(study), doctest::Contains("sample 0"));
}

TEST_CASE("estimate: dem.tension, dem.triaxial and dem.brazilian are timed over a few thousand steps, never run to "
          "their end") {
  // Each realization here is ~1e7 steps or more (minutes at least); before, --estimate ran one
  // whole (the default Model::measure_cost), so it took as long as the study's first sample.
  static const auto registry = app::make_registry();
  const auto dir = test::fresh_dir("estimate-lab-tests");
  const json base = {{"particles", 600}, {"porosity", 0.45}, {"threads", 1}, {"cache_dir", (dir / "cache").string()}};
  for (const json& model : {json{{"type", "dem.tension"}, {"strain_rate", 0.002}},
                            json{{"type", "dem.triaxial"}, {"strain_rate", 0.005}},
                            json{{"type", "dem.brazilian"}, {"strain_rate", 0.005}, {"min_diameters_across", 6.0}}}) {
    CAPTURE(model.dump());
    json m = base;
    m.update(model);
    json s = {{"name", "estimate_lab"},
              {"seed", 1},
              {"sampler", {{"type", "mc"}, {"samples", 1}}},
              {"model", m},
              {"execution", {{"samples_at_once", 1}}},
              {"output", {{"dir", (dir / "out").string()}, {"figures", false}}}};
    uq::Study study = uq::build_study(s, registry);
    const auto start = std::chrono::steady_clock::now();
    const uq::StudyEstimate e = uq::estimate_study(study);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    CAPTURE(e.method);
    CHECK(e.method.find("timed over 2000 and 4000 steps") != std::string::npos);
    // The prediction scales the timed steps to the whole realization: far more than the timing took.
    CHECK(e.seconds_per_sample > 10.0 * wall / 2.0);
    CHECK(wall < 300.0);
  }
}
