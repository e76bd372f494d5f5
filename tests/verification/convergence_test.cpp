#include <doctest/doctest.h>

#include <cmath>

#include "tests/field_support.hpp"
#include "tests/support.hpp"
#include "uq/run/runner.hpp"

using namespace rdea;
using nlohmann::json;

namespace {
uq::RunResult run(const json& j, bool resume = false) {
  uq::Study study = uq::build_study(j, test::registry());
  return uq::run_study(study, uq::RunOptions::quiet(resume));
}
}  // namespace

TEST_CASE("convergence control stops at the first batch whose interval is narrow enough, whatever the threads") {
  // y = 0.5 + 1.5 x1 − 2 x2 has σ = √12 = 3.464: a 95 % half-width below 0.2 needs
  // n ≈ (1.96 · 3.464 / 0.2)² ≈ 1150 samples; checks every 100 from 100, budget 5000.
  const auto dir = test::fresh_dir("convergence");
  auto study_with = [&](const std::string& name, int threads) {
    json s = test::linear_study(5000, dir / name, 77);
    s["execution"] = {{"samples_at_once", threads}};
    s["convergence"] = {{"targets", {{{"output", "y"}, {"statistic", "mean"}, {"half_width", 0.2}, {"relative", false}}}},
                        {"min_samples", 100},
                        {"batch", 100}};
    return s;
  };
  const auto one = run(study_with("one", 1));
  const auto two = run(study_with("two", 2));
  REQUIRE(one.converged);
  const json& c = one.summary["convergence"];
  const std::size_t used = c["samples_used"].get<std::size_t>();
  CHECK(used >= 900);
  CHECK(used <= 1500);
  CHECK(one.n_done == used);  // nothing beyond the deciding batch was run
  CHECK(c["trace"].back()["met"] == true);
  CHECK(c["trace"][c["trace"].size() - 2]["met"] == false);  // the batch before was not enough
  CHECK(c["trace"].back()["targets"][0]["half_width"].get<double>() <= 0.2);
  // The same batch with 2 threads: the check sees exactly the samples below its boundary.
  CHECK(two.summary["convergence"]["samples_used"] == c["samples_used"]);
  CHECK(two.summary["outputs"]["y"]["mean"] == one.summary["outputs"]["y"]["mean"]);
  CHECK_FALSE(one.interrupted);
}

TEST_CASE("convergence control on a percentile, and a budget too small to converge") {
  const auto dir = test::fresh_dir("convergence-percentile");
  json s = test::linear_study(300, dir / "p", 78);
  s["convergence"] = {{"targets", {{{"output", "y"}, {"statistic", "percentile"}, {"level", 90}, {"half_width", 0.001}}}},
                      {"min_samples", 100},
                      {"batch", 100}};
  const auto r = run(s);
  CHECK_FALSE(r.converged);  // 0.1 % relative on the 90th percentile needs far more than 300
  CHECK(r.n_done == 300);
  CHECK(r.summary["convergence"]["trace"].size() == 3);
  CHECK(r.summary["convergence"]["converged"] == false);
}

TEST_CASE("convergence targets must be scalar outputs") {
  json s = test::linear_study(10, "/tmp/unused");
  s["convergence"] = {{"targets", {{{"output", "z"}, {"half_width", 0.1}}}}};
  try {
    uq::build_study(s, test::registry());
    FAIL("expected an InputError");
  } catch (const uq::InputError& e) {
    CHECK(e.issues()[0].path == "/convergence/targets/0/output");
  }
}
