// Issue 43 item 3: a second Ctrl-C (SIGINT or SIGTERM) or the --max-wall deadline stops the DEM
// realization in flight within a step, with the journal intact and the sample left pending (not
// a failure, not a result), so --resume runs it again (docs/reliability.md "Faults"). The faults
// are sent on observed progress (the journal's "started" line, the handler's own message), never
// after a sleep sized from a timed run.
#include <doctest/doctest.h>

#include <sys/wait.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <thread>

#include "tests/support.hpp"
#include "uq/store/journal.hpp"

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

/// One dem.ucs realization of ~2e7 steps (600 spheres at strain_rate 0.005 /s): minutes, even on
/// an idle machine, so a run that exits within seconds was stopped in flight.
json long_realization(const fs::path& dir) {
  return {{"name", "halt"},
          {"seed", 1},
          {"sampler", {{"type", "mc"}, {"samples", 2}}},
          {"model", {{"type", "dem.ucs"}, {"particles", 600}, {"porosity", 0.45}, {"strain_rate", 0.005},
                     {"threads", 1}, {"cache_dir", (dir / "cache").string()}}},
          {"execution", {{"samples_at_once", 1}}},
          {"output", {{"dir", (dir / "out").string()}, {"figures", false}}}};
}

/// Waits until `file` holds `text` while `pid` runs; false if it exited first.
bool wait_for_text(const fs::path& file, const std::string& text, pid_t pid) {
  while (rdea::test::still_running(pid)) {
    if (rdea::test::read_text(file).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

int exit_status(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

/// The journal of a halted run: sample 0 started, no sample finished, both pending.
void check_nothing_recorded(const fs::path& out) {
  const auto journal = rdea::uq::Journal::read(out / "journal.jsonl");
  CHECK(rdea::test::read_text(out / "journal.jsonl").find("{\"s\":0}") != std::string::npos);
  for (const auto& r : journal.records) CHECK(r.status == rdea::uq::SampleStatus::pending);
  CHECK(rdea::test::journal_results(out / "journal.jsonl") == 0);
}

}  // namespace

TEST_CASE("halt: a second SIGINT stops the DEM realization in flight, exit 130, the sample pending") {
  for (const int sig : {SIGINT, SIGTERM}) {
    CAPTURE(sig);
    const auto dir = rdea::test::fresh_dir(sig == SIGINT ? "halt-int" : "halt-term");
    rdea::test::write_text(dir / "study.json", long_realization(dir).dump());
    const fs::path log = dir / "log.txt";
    const pid_t pid = rdea::test::start_rdea({"run", (dir / "study.json").string(), "--progress", "none", "--no-figures"}, log);
    REQUIRE(pid > 0);
    // In flight: its "started" line is journaled (the packing is made before, at build time).
    REQUIRE(wait_for_text(dir / "out/journal.jsonl", "{\"s\":0}", pid));
    ::kill(pid, sig);
    REQUIRE(wait_for_text(log, "Ctrl-C again to stop now", pid));
    const auto second = std::chrono::steady_clock::now();
    ::kill(pid, sig);
    const int code = exit_status(pid);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - second).count();
    const std::string output = rdea::test::read_text(log);
    CAPTURE(output);
    CHECK(code == 130);
    MESSAGE("stopped " << seconds << " s after the second signal");
    CHECK(seconds < 30.0);  // the realization alone needs minutes; the stop is within a step (ms)
    CHECK(output.find("stopping the samples in flight now") != std::string::npos);
    CHECK(output.find("continue with: rdea run") != std::string::npos);
    check_nothing_recorded(dir / "out");
  }
}

TEST_CASE("halt: --max-wall stops the realization in flight at the deadline, exit 130, resumable") {
  const auto dir = rdea::test::fresh_dir("halt-wall");
  rdea::test::write_text(dir / "study.json", long_realization(dir).dump());
  const auto start = std::chrono::steady_clock::now();
  const auto r = rdea::test::run_rdea("run '" + (dir / "study.json").string() + "' --progress lines --no-figures --max-wall 2");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CAPTURE(r.output);
  CHECK(r.exit_code == 130);
  CHECK(seconds < 60.0);
  CHECK(r.output.find("--max-wall deadline is reached") != std::string::npos);
  check_nothing_recorded(dir / "out");
  // The journal is usable: --resume takes the directory (and stops at its own deadline again).
  const auto again = rdea::test::run_rdea("run '" + (dir / "study.json").string() + "' --resume --progress none --no-figures --max-wall 1");
  CAPTURE(again.output);
  CHECK(again.exit_code == 130);
  check_nothing_recorded(dir / "out");
}
