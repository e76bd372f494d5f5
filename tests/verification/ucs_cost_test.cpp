// dem.ucs: the cost probe behind `rdea run --estimate` predicts the steps of the full test, and
// automatic threads inside a realization leave its results unchanged.
#include <doctest/doctest.h>

#include <cstdlib>
#include <cstring>

#include "apps/components.hpp"
#include "tests/support.hpp"
#include "uq/run/runner.hpp"

using namespace rdea;
using nlohmann::json;

namespace {

json small_ucs(const std::filesystem::path& dir) {
  return {{"name", "ucs-cost"},
          {"seed", 3},
          {"sampler", {{"type", "mc"}, {"samples", 1}}},
          {"model", {{"type", "dem.ucs"}, {"particles", 600}, {"porosity", 0.45}, {"store_alpha", false},
                     {"cache_dir", (dir / "cache").string()}}},
          {"output", {{"dir", (dir / "out").string()}, {"figures", false}}}};
}

double diagnostic(const uq::Evaluation& e, const std::string& name) {
  for (const auto& [key, value] : e.diagnostics) {
    if (key == name) return value;
  }
  FAIL("no diagnostic " << name);
  return 0.0;
}

/// b ran on a scene that adapted between 2 threads and 1 (the tuner's share strictly between 0
/// and 1: both were used) and its scalars are bitwise a's (one thread).
void check_adapted_and_bitwise(const uq::Evaluation& a, const uq::Evaluation& b) {
  REQUIRE(a.ok);
  REQUIRE(b.ok);
  CHECK(diagnostic(b, "threads") == 2.0);
  const double share = diagnostic(b, "multi_thread_share");  // written only by an adapting scene
  CHECK(share > 0.0);
  CHECK(share < 1.0);
  REQUIRE(a.scalars.size() == b.scalars.size());
  CHECK(std::memcmp(a.scalars.data(), b.scalars.data(), a.scalars.size() * sizeof(double)) == 0);
}

}  // namespace

TEST_CASE("dem.ucs cost probe: the faster loading predicts the full run's steps") {
  static const auto registry = app::make_registry();
  const auto dir = test::fresh_dir("ucs-cost");
  uq::Study study = uq::build_study(small_ucs(dir), registry);
  uq::SampleInput input;
  input.study_seed = 3;
  const uq::CostSample c = study.model->measure_cost(input);
  const uq::Evaluation full = study.model->evaluate(input);
  REQUIRE(full.ok);
  double predicted = 0;
  for (const auto& [key, value] : c.detail) {
    if (key == "predicted_steps") predicted = value;
  }
  const double steps = diagnostic(full, "steps");
  // Same strain path at the same step in a fifth of the steps; the faster loading moves the peak
  // and the stop strain by a few per cent (docs/accuracy-cost.md, "Strain rate" and "Cost model").
  CHECK(predicted == doctest::Approx(steps).epsilon(0.25));
  CHECK(c.seconds > 0.0);
  CHECK(c.record_bytes > 8.0 * 100);  // the stress curve alone has > 100 points
  CHECK(diagnostic(full, "memory_mb") > 0.0);
  CHECK(diagnostic(full, "memory_mb") < 20.0);  // 600 particles: ~2 kB per particle at most
}

TEST_CASE("dem.ucs: automatic threads (the cores the runner leaves) give bitwise the results of one thread") {
  static const auto registry = app::make_registry();
  const auto dir = test::fresh_dir("ucs-threads");
  uq::Study study = uq::build_study(small_ucs(dir), registry);
  CHECK(study.model->splits_samples());
  uq::SampleInput one, two;
  one.study_seed = two.study_seed = 3;
  one.threads = 1;
  two.threads = 2;
  // The tuner must switch even when the machine is loaded (ctest -j, CI): without this its idle
  // check would rightly keep one thread and the switch would not be tested.
  setenv("RDEA_DEM_NO_IDLE_CHECK", "1", 1);
  const uq::Evaluation a = study.model->evaluate(one);
  const uq::Evaluation b = study.model->evaluate(two);
  unsetenv("RDEA_DEM_NO_IDLE_CHECK");
  REQUIRE(a.ok);
  CHECK(diagnostic(a, "threads") == 1.0);
  // Automatic threads adapt (dem/thread_tuner.hpp): the run switched between 2 threads and 1
  // (single-thread probes, then 2-thread steps) and must still equal the single-thread run bitwise.
  check_adapted_and_bitwise(a, b);
}

TEST_CASE("dem.ucs: an explicit threads count is the most a realization uses, adapted like the automatic one") {
  static const auto registry = app::make_registry();
  const auto dir = test::fresh_dir("ucs-explicit-threads");
  json doc = small_ucs(dir);
  uq::Study one_thread = uq::build_study(doc, registry);
  doc["model"]["threads"] = 2;
  uq::Study two_threads = uq::build_study(doc, registry);
  uq::SampleInput input;
  input.study_seed = 3;
  // On busy cores 2 threads can be many times slower than 1 (issue 43); the tuner's probes choose.
  setenv("RDEA_DEM_NO_IDLE_CHECK", "1", 1);
  const uq::Evaluation a = one_thread.model->evaluate(input);
  const uq::Evaluation b = two_threads.model->evaluate(input);
  unsetenv("RDEA_DEM_NO_IDLE_CHECK");
  check_adapted_and_bitwise(a, b);
}
