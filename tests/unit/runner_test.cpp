#include <doctest/doctest.h>

#include <atomic>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>

#include "apps/components.hpp"
#include "tests/support.hpp"
#include "uq/store/hdf5_file.hpp"
#include "uq/store/journal.hpp"
#include "uq/run/progress.hpp"
#include "uq/run/runner.hpp"

using namespace rdea;
using nlohmann::json;

namespace {

uq::RunResult run(const json& study_json, uq::RunOptions options = {}) {
  static const auto registry = app::make_registry();
  uq::Study study = uq::build_study(study_json, registry);
  options.progress = uq::ProgressMode::none;
  return uq::run_study(study, options);
}

std::vector<double> outputs_of(const std::filesystem::path& dir, const std::string& name) {
  uq::Hdf5File f(dir / "results.h5", uq::Hdf5File::Mode::read_only);
  return f.read_doubles("/outputs/" + name);
}

bool bitwise_equal(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::memcmp(&a[i], &b[i], sizeof(double)) != 0) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("runner: scalar outputs are bitwise equal with 1 and 2 threads") {
  const auto dir = test::fresh_dir("threads");
  json one = test::linear_study(400, dir / "one");
  json two = test::linear_study(400, dir / "two");
  one["execution"] = {{"samples_at_once", 1}};
  two["execution"] = {{"samples_at_once", 2}};
  const auto r1 = run(one), r2 = run(two);
  CHECK(r1.n_done == 400);
  CHECK(r2.n_done == 400);
  CHECK(bitwise_equal(outputs_of(dir / "one", "y"), outputs_of(dir / "two", "y")));
  CHECK(r1.summary["outputs"]["y"] == r2.summary["outputs"]["y"]);
}

TEST_CASE("runner: a failing sample is recorded with its error and the study goes on") {
  const auto dir = test::fresh_dir("failures");
  json study = test::linear_study(300, dir / "out");
  study["model"]["fail_above"] = 0.0;  // y = 0.5 + 1.5 x1 − 2 x2 > 0 for part of the input space
  const auto r = run(study);
  CHECK(r.n_failed > 0);
  CHECK(r.n_done > 0);
  CHECK(r.n_done + r.n_failed == 300);
  CHECK(r.summary["n_failed"] == r.n_failed);
  CHECK(r.summary["outputs"]["y"]["n"] == r.n_done);
  CHECK(r.summary["outputs"]["y"]["max"].get<double>() <= 0.0);
  uq::Hdf5File f(dir / "out/results.h5", uq::Hdf5File::Mode::read_only);
  const auto errors = f.read_strings("/samples/error");
  const auto y = f.read_doubles("/outputs/y");
  std::size_t failed = 0;
  for (std::size_t i = 0; i < errors.size(); ++i) {
    if (!errors[i].empty()) {
      ++failed;
      CHECK(errors[i].find("exceeds fail_above") != std::string::npos);
      CHECK(std::isnan(y[i]));
    }
  }
  CHECK(failed == r.n_failed);
}

TEST_CASE("runner: --resume with retry_failed runs exactly the failed samples again, plain --resume keeps them") {
  const auto dir = test::fresh_dir("retry-failed");
  json study = test::linear_study(60, dir / "out");
  study["model"]["fail_above"] = 0.0;
  const auto first = run(study);
  REQUIRE(first.n_failed > 0);
  const auto y_before = outputs_of(dir / "out", "y");
  uq::RunOptions keep;
  keep.resume = true;
  CHECK(run(study, keep).evaluated == 0);  // nothing pending: the failures stay as recorded
  uq::RunOptions retry = keep;
  retry.retry_failed = true;
  const auto again = run(study, retry);
  CHECK(again.evaluated == first.n_failed);  // a deterministic failure fails again, and only those ran
  CHECK(again.n_failed == first.n_failed);
  CHECK(bitwise_equal(outputs_of(dir / "out", "y"), y_before));  // NaN where failed, the rest untouched
  const auto journal = uq::Journal::read(dir / "out" / "journal.jsonl");
  for (const auto& r : journal.records) CHECK(r.evaluations == (r.status == uq::SampleStatus::failed ? 2U : 1U));
}

TEST_CASE("runner: a journal from a version without a key the study now has at its default still resumes") {
  // An older rdea wrote the resolved study without a key added since (here: analytic.linear's
  // cost_s, at its default); resuming with this version must not call that a different study.
  const auto dir = test::fresh_dir("resume-new-key");
  json study = test::linear_study(20, dir / "out");
  study["sampler"]["samples"] = 10;
  REQUIRE(run(study).n_done == 10);
  const auto path = dir / "out" / "journal.jsonl";
  std::string text = test::read_text(path);
  const auto end = text.find('\n');
  json header = json::parse(text.substr(0, end));
  REQUIRE(header["study"]["model"].contains("cost_s"));
  header["study"]["model"].erase("cost_s");
  test::write_text(path, header.dump() + text.substr(end));
  study["sampler"]["samples"] = 20;
  uq::RunOptions resume;
  resume.resume = true;
  const auto r = run(study, resume);
  CHECK(r.evaluated == 10);
  CHECK(r.n_done == 20);
  json changed = study;  // a real difference is still refused
  changed["model"]["intercept"] = 9.0;
  CHECK_THROWS_AS(run(changed, resume), uq::OutputDirError);
}

TEST_CASE("runner: an interrupted run resumes to outputs bitwise equal to an uninterrupted one") {
  const auto dir = test::fresh_dir("resume-inprocess");
  json full = test::linear_study(300, dir / "full");
  full["model"]["cost_s"] = 0.002;
  run(full);

  json parted = test::linear_study(300, dir / "parted");
  parted["model"]["cost_s"] = 0.002;
  parted["execution"] = {{"samples_at_once", 2}};
  std::atomic<bool> stop{false};
  // Stop once 10 results are journaled (progress, not a clock: a busy machine only waits longer).
  std::jthread stopper([&] {
    while (test::journal_results(dir / "parted" / "journal.jsonl") < 10) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    stop = true;
  });
  uq::RunOptions first;
  first.stop = &stop;
  const auto r1 = run(parted, first);
  stopper.join();
  CHECK(r1.interrupted);
  CHECK(r1.n_pending > 0);

  uq::RunOptions again;
  again.resume = true;
  const auto r2 = run(parted, again);
  CHECK_FALSE(r2.interrupted);
  CHECK(r2.evaluated == r1.n_pending);  // nothing already done is redone
  CHECK(bitwise_equal(outputs_of(dir / "full", "y"), outputs_of(dir / "parted", "y")));
  // A stop lets the samples in flight finish, so every sample ran exactly once.
  uq::Hdf5File f(dir / "parted/results.h5", uq::Hdf5File::Mode::read_only);
  const auto status = f.read_doubles("/samples/wall_time");
  CHECK(status.size() == 300);
}

TEST_CASE("runner: on_tick is called on the calling thread with the counts, and a stop it sets interrupts the run") {
  const auto dir = test::fresh_dir("on-tick");
  json study = test::linear_study(200, dir / "out");
  study["model"]["cost_s"] = 0.01;  // 1 s of samples at least: a starved supervising loop still stops them early
  study["execution"] = {{"samples_at_once", 2}};
  std::atomic<bool> stop{false};
  const std::thread::id caller = std::this_thread::get_id();
  std::size_t calls = 0, last_finished = 0;
  bool same_thread = true, monotone = true, totals = true;
  uq::RunOptions options;
  options.stop = &stop;
  options.on_tick = [&](std::size_t finished, std::size_t failed, std::size_t total) {
    ++calls;
    same_thread = same_thread && std::this_thread::get_id() == caller;
    monotone = monotone && finished >= last_finished && failed <= finished;
    totals = totals && total == 200;
    last_finished = finished;
    if (finished >= 10) stop = true;  // as the Python module does on Ctrl-C
  };
  const auto r = run(study, options);
  CHECK(calls > 0);
  CHECK(same_thread);
  CHECK(monotone);
  CHECK(totals);
  CHECK(r.interrupted);
  CHECK(r.n_done >= 10);
  CHECK(r.n_pending > 0);
}

TEST_CASE("runner: an output directory holding a study is not overwritten without --resume") {
  const auto dir = test::fresh_dir("no-overwrite");
  const json study = test::linear_study(5, dir / "out");
  run(study);
  const std::string before = test::read_text(dir / "out/summary.json");
  CHECK_THROWS_WITH_AS(run(study), doctest::Contains("pass --resume"), uq::OutputDirError);
  CHECK(test::read_text(dir / "out/summary.json") == before);
}

TEST_CASE("runner: resuming with a different study is refused and names what changed, a new description is not") {
  const auto dir = test::fresh_dir("resume-changed");
  json study = test::linear_study(5, dir / "out");
  run(study);
  study["model"]["intercept"] = 7.0;
  uq::RunOptions options;
  options.resume = true;
  CHECK_THROWS_WITH_AS(run(study, options), doctest::Contains("/model/intercept: 0.5 -> 7.0"), uq::OutputDirError);
  // The description is free text: a study whose description alone was edited resumes.
  study["model"]["intercept"] = 0.5;
  study["description"] = "the same study, described anew";
  CHECK_NOTHROW(run(study, options));
}

TEST_CASE("runner: a Monte Carlo study extended on resume keeps its samples and adds new ones") {
  const auto dir = test::fresh_dir("extend");
  run(test::linear_study(20, dir / "small"));
  run(test::linear_study(50, dir / "large"));
  uq::RunOptions options;
  options.resume = true;
  const auto r = run(test::linear_study(50, dir / "small"), options);
  CHECK(r.evaluated == 30);
  CHECK(bitwise_equal(outputs_of(dir / "small", "y"), outputs_of(dir / "large", "y")));
}

TEST_CASE("runner: resuming with fewer samples than are finished is refused and says how many to keep") {
  // `--resume --samples 10` on a finished 50, and a plain --resume (the file's 20) after an
  // extension to 50, used to drop the finished samples beyond the count from results.h5 silently.
  const auto dir = test::fresh_dir("resume-shrink");
  run(test::linear_study(50, dir / "out"));
  uq::RunOptions options;
  options.resume = true;
  CHECK_THROWS_WITH_AS(run(test::linear_study(10, dir / "out"), options),
                       doctest::Contains("holds 40 finished samples beyond them (up to sample 50); resume with --samples 50"),
                       uq::OutputDirError);
  run(test::linear_study(20, dir / "grown"));
  run(test::linear_study(50, dir / "grown"), options);  // extended
  CHECK_THROWS_WITH_AS(run(test::linear_study(20, dir / "grown"), options), doctest::Contains("--samples 50"),
                       uq::OutputDirError);
  CHECK(run(test::linear_study(50, dir / "grown"), options).evaluated == 0);
  CHECK(outputs_of(dir / "grown", "y").size() == 50);  // nothing was dropped by the refusals
}

TEST_CASE("runner: series outputs are stored per sample") {
  const auto dir = test::fresh_dir("series");
  run(test::linear_study(4, dir / "out"));
  uq::Hdf5File f(dir / "out/results.h5", uq::Hdf5File::Mode::read_only);
  const auto values = f.read_doubles("/series/partial_sums/values");
  const auto y = f.read_doubles("/outputs/y");
  REQUIRE(values.size() == 4 * 2);
  for (std::size_t i = 0; i < 4; ++i) CHECK(values[i * 2 + 1] == y[i]);  // the last partial sum is y
}

TEST_CASE("runner: random fields reach the model's points through the field hook") {
  // fields.probe on a 20 × 20 × 5 grid, white noise (theta = 0) with a lognormal marginal:
  // every value independent with mean 1 and std 0.3.
  const auto dir = test::fresh_dir("field-hook");
  json study = {{"name", "hook"},
                {"seed", 3},
                {"sampler", {{"type", "mc"}, {"samples", 4}}},
                {"fields",
                 {{"alpha",
                   {{"kernel", {{"type", "squared_exponential"}, {"theta", 0.0}}},
                    {"marginal", {{"type", "lognormal"}, {"mean", 1.0}, {"cov", 0.3}}}}}}},
                {"model", {{"type", "fields.probe"}, {"lower", {0, 0, 0}}, {"upper", {1, 1, 1}}, {"n", {20, 20, 5}}}},
                {"output", {{"dir", (dir / "out").string()}, {"figures", false}}}};
  const auto r = run(study);
  REQUIRE(r.n_done == 4);
  uq::Hdf5File f(dir / "out/results.h5", uq::Hdf5File::Mode::read_only);
  const auto means = f.read_doubles("/outputs/alpha_mean");
  const auto mins = f.read_doubles("/outputs/alpha_min");
  for (std::size_t i = 0; i < 4; ++i) {
    // Mean of 2000 independent values: |mean − 1| < 4 · 0.3/√2000.
    CHECK(std::abs(means[i] - 1.0) < 4.0 * 0.3 / std::sqrt(2000.0));
    CHECK(mins[i] > 0.0);
  }
  CHECK(means[0] != means[1]);  // each sample its own field
  CHECK(f.read_doubles("/series/alpha/values").size() == 4 * 2000);
  CHECK(r.summary["field_setup"]["alpha.white_noise"] == 1.0);  // θ = 0: no generator was set up
}

TEST_CASE("failure policy: abort stops after the first failure, retry re-runs a failed sample and counts it") {
  const auto dir = test::fresh_dir("policy");
  json abort_study = test::linear_study(200, dir / "abort");
  abort_study["model"]["fail_above"] = 0.0;
  abort_study["execution"] = {{"samples_at_once", 1}, {"failure_policy", "abort"}};
  const auto a = run(abort_study);
  CHECK(a.aborted);
  CHECK_FALSE(a.interrupted);
  CHECK(a.n_failed == 1);
  CHECK(a.n_pending > 0);
  CHECK(a.summary["aborted"].get<std::string>().find("abort") != std::string::npos);

  json retry_study = test::linear_study(50, dir / "retry");
  retry_study["model"]["fail_above"] = 0.0;
  retry_study["execution"] = {{"samples_at_once", 2}, {"failure_policy", "retry"}, {"retries", 2}};
  const auto r = run(retry_study);
  CHECK(r.n_failed > 0);
  const auto journal = uq::Journal::read(dir / "retry" / "journal.jsonl");
  for (const auto& rec : journal.records) {
    // A deterministic failure fails again: 1 + 2 attempts, each started and recorded.
    CHECK(rec.evaluations == (rec.status == uq::SampleStatus::failed ? 3u : 1u));
  }
}

namespace {
// A model that can split a sample over threads, to check the automatic choice.
class SplittingModel final : public uq::Model {
 public:
  SplittingModel() : Model({{"y", uq::OutputKind::scalar, "1", "threads it was given"}}) {}
  [[nodiscard]] bool splits_samples() const override { return true; }

 protected:
  void evaluate_impl(const uq::SampleInput& input, uq::Outputs& out) const override {
    out.set("y", static_cast<double>(input.threads));
  }
};
}  // namespace

TEST_CASE("runner: automatic parallelism runs samples side by side and gives idle cores to a splitting model") {
  uq::Study study;
  study.execution.samples_at_once = 0;
  study.model = std::make_unique<SplittingModel>();
  // 24 samples on 2 cores: two at once, one thread each, until only one is left to start.
  uq::Parallelism p = uq::choose_parallelism(study, 24, 2);
  CHECK(p.automatic);
  CHECK(p.samples_at_once == 2);
  CHECK(p.threads_per_sample(24) == 1);
  CHECK(p.threads_per_sample(2) == 1);
  CHECK(p.threads_per_sample(1) == 2);  // the last sample takes the core the finished worker leaves
  CHECK(p.describe(24).find("2 samples at once on 2 cores") != std::string::npos);
  // One sample on 8 cores: one at a time, 8 threads.
  p = uq::choose_parallelism(study, 1, 8);
  CHECK(p.samples_at_once == 1);
  CHECK(p.threads_per_sample(1) == 8);
  // 3 samples on 8 cores: 3 at once, 2 threads each (8/3 rounded down).
  p = uq::choose_parallelism(study, 3, 8);
  CHECK(p.samples_at_once == 3);
  CHECK(p.threads_per_sample(3) == 2);
  // A fixed count is taken as given and never splits a sample.
  study.execution.samples_at_once = 3;
  p = uq::choose_parallelism(study, 24, 2);
  CHECK(!p.automatic);
  CHECK(p.samples_at_once == 3);
  CHECK(p.threads_per_sample(1) == 1);
  CHECK(p.describe(24).find("execution.samples_at_once 3") != std::string::npos);
  // A model that does not split: one thread per sample whatever is left.
  study.execution.samples_at_once = 0;
  study.model.reset();
  p = uq::choose_parallelism(study, 1, 4);
  CHECK(p.threads_per_sample(1) == 1);
  CHECK(uq::available_cores() >= 1);
}

TEST_CASE("runner: summary.json records the parallelism chosen and the peak memory") {
  const auto dir = test::fresh_dir("parallelism");
  json study = test::linear_study(20, dir / "out");
  study["execution"] = json::object();  // automatic
  const auto r = run(study);
  CHECK(r.n_done == 20);
  CHECK(r.parallelism.find("automatic") != std::string::npos);
  const json& e = r.summary["execution"];
  CHECK(e["cores"].get<unsigned>() == uq::available_cores());
  CHECK(e["samples_at_once"].get<std::size_t>() == std::min<std::size_t>(20, uq::available_cores()));
  CHECK(e["peak_rss_mb"].get<double>() > 1.0);
  CHECK(e["parallelism"].get<std::string>() == r.parallelism);
}

TEST_CASE("progress: the line shows what the sample in flight says about itself, the final line does not") {
  std::FILE* out = std::tmpfile();
  REQUIRE(out != nullptr);
  uq::Progress progress(10, 0, uq::ProgressMode::lines, out);
  progress.update(0, 0, "sample 3: strain 0.41 %");  // not due yet (lines: every 10 % or 30 s)
  std::fflush(out);
  CHECK(std::ftell(out) == 0);
  uq::Progress bar(10, 0, uq::ProgressMode::bar, out);
  bar.update(1, 0, "sample 3: strain 0.41 %");  // a sample finished: due at once
  bar.finish(2, 0);
  std::fflush(out);
  std::rewind(out);
  std::string text(4096, '\0');
  text.resize(std::fread(text.data(), 1, text.size(), out));
  std::fclose(out);
  CAPTURE(text);
  CHECK(text.find("1/10  ") != std::string::npos);
  CHECK(text.find(" | sample 3: strain 0.41 %") != std::string::npos);
  const std::string final_line = text.substr(text.rfind('\r'));
  CHECK(final_line.find("2/10") != std::string::npos);
  CHECK(final_line.find("sample 3") == std::string::npos);
}
