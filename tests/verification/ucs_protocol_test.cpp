// dem.ucs loading protocol: elastic_rate_factor loads faster only while the sample is linear
// elastic (no bond broken yet), so the answer stays that of the constant rate (docs/accuracy-cost.md).
#include <doctest/doctest.h>

#include <algorithm>
#include <map>

#include "apps/components.hpp"
#include "dem/models/ucs_model.hpp"
#include "tests/support.hpp"
#include "uq/run/runner.hpp"

using namespace rdea;
using nlohmann::json;

namespace {

json protocol_study(const std::filesystem::path& dir, double factor) {
  return {{"name", "ucs-protocol"},
          {"seed", 5},
          {"sampler", {{"type", "mc"}, {"samples", 1}}},
          {"model", {{"type", "dem.ucs"}, {"particles", 600}, {"porosity", 0.45}, {"store_alpha", false},
                     {"time_step", 1e-7}, {"elastic_rate_factor", factor}, {"cache_dir", (dir / "cache").string()}}},
          {"output", {{"dir", (dir / "out").string()}, {"figures", false}}}};
}

struct Run {
  uq::Evaluation e;
  std::vector<std::string> names;
  double scalar(const std::string& name) const {
    const auto it = std::find(names.begin(), names.end(), name);
    REQUIRE(it != names.end());
    return e.scalars[static_cast<std::size_t>(it - names.begin())];
  }
  double diagnostic(const std::string& name) const {
    for (const auto& [key, value] : e.diagnostics) {
      if (key == name) return value;
    }
    FAIL("no diagnostic " << name);
    return 0.0;
  }
};

const uq::Registry& registry() {
  static const auto r = app::make_registry();
  return r;
}

uq::SampleInput sample_input() {
  uq::SampleInput input;
  input.study_seed = 5;
  input.threads = 1;
  return input;
}

Run run(const std::filesystem::path& dir, double factor) {
  uq::Study study = uq::build_study(protocol_study(dir, factor), registry());
  return {study.model->evaluate(sample_input()), study.model->scalar_names()};
}

/// The estimate's cost probe of study `s` (its detail) and the full realization it predicts.
struct Estimated {
  std::map<std::string, double> detail;
  Run full;
};
Estimated estimate_and_run(const json& s) {
  uq::Study study = uq::build_study(s, registry());
  const uq::CostSample c = study.model->measure_cost(sample_input());
  Estimated e{{c.detail.begin(), c.detail.end()}, {study.model->evaluate(sample_input()), study.model->scalar_names()}};
  REQUIRE(e.full.e.ok);
  return e;
}

}  // namespace

TEST_CASE("dem.ucs loading protocol: 4x faster until the first break costs fewer steps and keeps E and UCS") {
  const auto dir = test::fresh_dir("ucs-protocol");
  const Run slow = run(dir, 1.0), fast = run(dir, 4.0);
  REQUIRE(slow.e.ok);
  REQUIRE(fast.e.ok);
  // The uniform sample breaks its first bond late (about half the peak strain): a quarter of the
  // elastic steps saves at least a quarter of the run.
  CHECK(fast.diagnostic("steps") < 0.75 * slow.diagnostic("steps"));
  // Linear elastic until the first break: E (10-50 % of the UCS, inside the fast phase) differs
  // only by the inertia of the faster loading (4 /s strains this sample by ~1e-4 per wave
  // transit against a peak strain of ~7e-3); UCS and its strain within the ±1.5 % a single
  // realization scatters with any change of round-off (docs/accuracy-cost.md, "DEM time step").
  CHECK(fast.scalar("young_modulus") == doctest::Approx(slow.scalar("young_modulus")).epsilon(0.005));
  CHECK(fast.scalar("ucs") == doctest::Approx(slow.scalar("ucs")).epsilon(0.03));
  CHECK(fast.scalar("strain_at_ucs") == doctest::Approx(slow.scalar("strain_at_ucs")).epsilon(0.03));
  // The platens are back at strain_rate long before the stop: same per-transit strain reported.
  CHECK(fast.diagnostic("strain_per_transit") == slow.diagnostic("strain_per_transit"));
}

TEST_CASE("dem.ucs loading protocol: a factor that makes the loading dynamic is refused with its name") {
  const auto dir = test::fresh_dir("ucs-protocol-dynamic");
  const Run r = run(dir, 100.0);
  CHECK_FALSE(r.e.ok);
  CHECK(r.e.error.find("elastic_rate_factor 100") != std::string::npos);
  CHECK(r.e.error.find("max_strain_per_transit") != std::string::npos);
}

TEST_CASE("dem.ucs loading protocol: the estimate's cost probe predicts the steps of a fast-start run") {
  // The probe loads k = kCostProbeSpeedup (2.5) x faster; its elastic phase runs at the faster of k and the
  // realization's elastic_rate_factor, and each phase's steps are scaled by its own rate ratio.
  const auto [detail, full] = estimate_and_run(protocol_study(test::fresh_dir("ucs-protocol-estimate"), 4.0));
  // Until the first break the strain path is the same: its steps scale exactly with the rate.
  constexpr double k = rdea::dem::UcsModel::kCostProbeSpeedup;
  CHECK(detail.at("probe_elastic_steps") * std::max(k, 4.0) / 4.0 ==
        doctest::Approx(full.diagnostic("elastic_steps")).epsilon(0.02));
  // After it, faster loading runs further past the peak before the stop (inertia: + 9 % of
  // strain here), so the estimate errs on the long side; this uniform sample breaks its first
  // bond just before the peak, the worst case for that share (the paper's breaks start at ~45 %
  // of the peak strain).
  const double predicted = detail.at("predicted_steps");
  CHECK(predicted >= 0.95 * full.diagnostic("steps"));
  CHECK(predicted <= 1.5 * full.diagnostic("steps"));
}

TEST_CASE("dem.ucs: a study already loaded fast is probed at most kCostProbePerTransit strain per wave transit, and still predicted") {
  // 4 /s on the 600-particle sample strains it by 1.1e-4 per transit: 2.5x that (2.8e-4) would be
  // past the cap (2.5e-4), so the probe loads ~2.2x faster instead and scales by that.
  json s = protocol_study(test::fresh_dir("ucs-protocol-capped"), 1.0);
  s["model"]["strain_rate"] = 4.0;
  const auto [detail, full] = estimate_and_run(s);
  const double per_transit = full.diagnostic("strain_per_transit");
  CAPTURE(per_transit);
  constexpr double k = rdea::dem::UcsModel::kCostProbeSpeedup;
  const double expected = std::clamp(rdea::dem::UcsModel::kCostProbePerTransit / per_transit, 1.0, k);
  CHECK(expected < k);    // the cap binds here
  CHECK(expected > 1.5);  // and the probe still runs faster than the run
  CHECK(detail.at("probe_speedup") == doctest::Approx(expected).epsilon(1e-12));
  CHECK(detail.at("predicted_steps") == doctest::Approx(full.diagnostic("steps")).epsilon(0.25));
}
