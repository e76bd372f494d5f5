// Framework overhead per sample: what the runner costs beyond the model itself (sampling,
// journal lines, bookkeeping, results.h5 and summary at the end). The analytic model's own work
// is a few multiplications, so the time per sample is the overhead.
// Run: build/release/bench/rdea_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <filesystem>

#include "apps/components.hpp"
#include "uq/run/runner.hpp"
#include "uq/core/stream.hpp"
#include "uq/study/study.hpp"

namespace {

nlohmann::json study_json(std::int64_t samples, std::int64_t threads, const std::string& dir) {
  return {{"name", "bench"},
          {"seed", 1},
          {"parameters",
           {{"x1", {{"type", "normal"}, {"mean", 0.0}, {"std", 1.0}}},
            {"x2", {{"type", "uniform"}, {"lower", 0.0}, {"upper", 1.0}}}}},
          {"sampler", {{"type", "mc"}, {"samples", samples}}},
          {"model", {{"type", "analytic.linear"}, {"coefficients", {{"x1", 1.0}, {"x2", 2.0}}}}},
          {"execution", {{"threads", threads}}},
          {"output", {{"dir", dir}, {"figures", false}}}};
}

void BM_StudyOverheadPerSample(benchmark::State& state) {
  const auto registry = rdea::app::make_registry();
  const auto samples = state.range(0);
  const auto threads = state.range(1);
  const std::string dir = std::string(RDEA_BENCH_TMP) + "/overhead";
  for (auto _ : state) {
    state.PauseTiming();
    std::filesystem::remove_all(dir);
    rdea::uq::Study study = rdea::uq::build_study(study_json(samples, threads, dir), registry);
    state.ResumeTiming();
    const auto result = rdea::uq::run_study(study, rdea::uq::RunOptions::quiet());
    benchmark::DoNotOptimize(result.n_done);
  }
  // Samples per second of wall time (workers are other threads, so CPU time of this one misleads).
  state.SetItemsProcessed(state.iterations() * samples);
}
BENCHMARK(BM_StudyOverheadPerSample)
    ->Args({1000, 1})
    ->Args({1000, 2})
    ->Args({10000, 1})
    ->Args({10000, 2})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_StudyLoading(benchmark::State& state) {
  const auto registry = rdea::app::make_registry();
  const auto json = study_json(100, 1, "unused");
  for (auto _ : state) {
    auto study = rdea::uq::build_study(json, registry);
    benchmark::DoNotOptimize(study.seed);
  }
}
BENCHMARK(BM_StudyLoading)->Unit(benchmark::kMicrosecond);

void BM_StreamNormal(benchmark::State& state) {
  rdea::uq::Stream stream(1, 0, rdea::uq::StreamPurpose::model);
  for (auto _ : state) benchmark::DoNotOptimize(stream.normal());
}
BENCHMARK(BM_StreamNormal);

}  // namespace

BENCHMARK_MAIN();
