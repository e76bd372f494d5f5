#include <doctest/doctest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>

#include "tests/support.hpp"
#include "uq/store/hdf5_file.hpp"
#include "uq/store/journal.hpp"

using namespace rdea;

namespace {

/// Starts `rdea run STUDY` as a child process and SIGKILLs it once `finished` samples are in the
/// journal. Returns how many result lines the journal held at the kill.
std::size_t run_and_kill(const std::filesystem::path& study, const std::filesystem::path& out, std::size_t finished) {
  const pid_t pid = test::start_rdea({"run", study.string(), "--no-figures", "--progress", "none"});
  REQUIRE(pid >= 0);
  const auto journal = out / "journal.jsonl";
  CHECK(test::wait_for_results(journal, finished, pid));  // by progress: a busy machine only waits longer
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  CHECK(WIFSIGNALED(status));  // killed before it could finish
  return test::journal_results(journal);
}

std::vector<double> outputs_of(const std::filesystem::path& dir) {
  uq::Hdf5File f(dir / "results.h5", uq::Hdf5File::Mode::read_only);
  return f.read_doubles("/outputs/y");
}

}  // namespace

TEST_CASE("resume after SIGKILL: outputs bitwise equal to an uninterrupted run, nothing done twice") {
  const auto dir = test::fresh_dir("kill");
  const std::size_t n = 200;
  auto make = [&](const std::string& name) {
    auto study = test::linear_study(n, dir / name);
    study["model"]["cost_s"] = 0.004;
    study["execution"] = {{"samples_at_once", 2}};
    test::write_text(dir / (name + ".json"), study.dump());
    return dir / (name + ".json");
  };
  const auto reference = test::run_rdea("run '" + make("reference").string() + "' --no-figures --progress none");
  REQUIRE(reference.exit_code == 0);
  const auto expected = outputs_of(dir / "reference");

  for (const std::size_t kill_at : {std::size_t{1}, std::size_t{60}, std::size_t{150}}) {
    CAPTURE(kill_at);
    const std::string name = "killed" + std::to_string(kill_at);
    const auto study = make(name);
    const std::size_t finished_at_kill = run_and_kill(study, dir / name, kill_at);
    CHECK(finished_at_kill >= kill_at);
    CHECK(finished_at_kill < n);

    const auto contents = uq::Journal::read(dir / name / "journal.jsonl");
    std::vector<bool> done_before(n, false);
    for (const auto& r : contents.records) done_before[r.index] = r.status != uq::SampleStatus::pending;

    const auto resumed = test::run_rdea("run '" + study.string() + "' --resume --no-figures --progress none");
    CAPTURE(resumed.output);
    REQUIRE(resumed.exit_code == 0);

    const auto got = outputs_of(dir / name);
    REQUIRE(got.size() == expected.size());
    CHECK(std::memcmp(got.data(), expected.data(), n * sizeof(double)) == 0);

    uq::Hdf5File f(dir / name / "results.h5", uq::Hdf5File::Mode::read_only);
    const auto evaluations = f.read_doubles("/samples/wall_time");  // present for every sample
    CHECK(evaluations.size() == n);
    const auto after = uq::Journal::read(dir / name / "journal.jsonl");
    std::size_t total = 0, redone = 0;
    for (const auto& r : after.records) {
      CHECK(r.status == uq::SampleStatus::done);
      total += r.evaluations;
      if (done_before[r.index]) CHECK(r.evaluations == 1);  // finished before the kill: never rerun
      if (r.evaluations > 1) ++redone;
    }
    // Only samples in flight at the kill (at most one per thread) run twice.
    CHECK(redone <= 2);
    CHECK(total == n + redone);
  }
}
