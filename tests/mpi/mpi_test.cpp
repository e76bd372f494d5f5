#include <doctest/doctest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <random>
#include <thread>

#include "tests/support.hpp"
#include "uq/store/hdf5_file.hpp"

using namespace rdea;

// Runs `mpirun -np K rdea run ...` (OpenMPI from Debian; --oversubscribe lets 3 ranks share 2 cores;
// root needs OMPI_ALLOW_RUN_AS_ROOT, set here). Declares its rank counts: 1 (no MPI), 2 and 3.

namespace {

std::string mpirun(int ranks, const std::string& args) {
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  return "mpirun -np " + std::to_string(ranks) + " --oversubscribe " + std::string(RDEA_EXE) + " " + args;
}

test::CommandResult shell(const std::string& command) {
  test::CommandResult result;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  REQUIRE(pipe != nullptr);
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) result.output.append(buffer, n);
  const int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::vector<double> outputs(const std::filesystem::path& dir) {
  uq::Hdf5File f(dir / "results.h5", uq::Hdf5File::Mode::read_only);
  return f.read_doubles("/outputs/y");
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

/// Starts `mpirun -np 3 rdea run STUDY --out OUT` in a process group of its own (its output to
/// `log`, or nowhere).
pid_t start_mpi_job(const std::string& study, const std::filesystem::path& out, const std::filesystem::path& log = {}) {
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    ::setpgid(0, 0);
    const std::string sink = log.empty() ? std::string("/dev/null") : "'" + log.string() + "'";
    const std::string command = mpirun(3, "run '" + study + "' --out '" + out.string() + "' --no-figures --progress none") + " >" + sink + " 2>&1";
    ::execl("/bin/sh", "sh", "-c", command.c_str(), nullptr);
    ::_exit(127);
  }
  return pid;
}

/// Processes (other than this one) whose command line names `path`: mpirun and the ranks of a job
/// writing there. Read from /proc, since `pgrep -f PATH` run through a shell matches that shell too.
std::vector<pid_t> processes_naming(const std::filesystem::path& path) {
  std::vector<pid_t> found;
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const auto pid = static_cast<pid_t>(std::stol(name));
    if (pid == ::getpid()) continue;
    std::string cmdline = test::read_text(entry.path() / "cmdline");
    std::replace(cmdline.begin(), cmdline.end(), '\0', ' ');
    if (cmdline.find(path.string()) != std::string::npos) found.push_back(pid);
  }
  return found;
}

/// The rank-0 process of the job writing to `out` (its OMPI_COMM_WORLD_RANK), or 0 while none is seen.
pid_t rank0_of(const std::filesystem::path& out) {
  for (const pid_t p : processes_naming(out)) {
    std::string environ = test::read_text("/proc/" + std::to_string(p) + "/environ");
    std::replace(environ.begin(), environ.end(), '\0', '\n');
    if (("\n" + environ).find("\nOMPI_COMM_WORLD_RANK=0\n") != std::string::npos) return p;
  }
  return 0;
}

/// SIGKILLs the job (mpirun and every rank) and waits until none of its processes is left.
/// True if it was still running (killed), false if it had finished.
bool kill_mpi_job(pid_t pid, const std::filesystem::path& out) {
  // OpenMPI puts its ranks in process groups of their own: kill every process naming this output dir.
  ::kill(-pid, SIGKILL);
  for (const pid_t p : processes_naming(out)) ::kill(p, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  // Killed ranks are reaped by their parents; wait for them by observation, not for a fixed time.
  while (!processes_naming(out).empty()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return WIFSIGNALED(status);
}

}  // namespace

TEST_CASE("mpi: 1, 2 and 3 ranks give bitwise equal results, also after resuming an extended study") {
  const auto dir = test::fresh_dir("mpi");
  test::write_text(dir / "study.json", test::linear_study(300, dir / "unused", 4).dump());
  const std::string study = (dir / "study.json").string();
  const auto serial = test::run_rdea("run '" + study + "' --out '" + (dir / "r1").string() + "' --no-figures --progress none");
  REQUIRE(serial.exit_code == 0);
  for (const int ranks : {2, 3}) {
    CAPTURE(ranks);
    const auto out = dir / ("r" + std::to_string(ranks));
    // First 150 samples, then resume with the full 300 (Monte Carlo extends).
    const auto part = shell(mpirun(ranks, "run '" + study + "' --out '" + out.string() + "' --samples 150 --no-figures --progress none"));
    CAPTURE(part.output);
    REQUIRE(part.exit_code == 0);
    const auto rest = shell(mpirun(ranks, "run '" + study + "' --out '" + out.string() + "' --resume --no-figures --progress none"));
    CAPTURE(rest.output);
    REQUIRE(rest.exit_code == 0);
    CHECK(rest.output.find("300 done") != std::string::npos);
    CHECK(same_bits(outputs(out), outputs(dir / "r1")));
  }
}

TEST_CASE("mpi: a bad study ends every rank with the message, once") {
  const auto r = shell(mpirun(2, "validate-not-a-command"));
  CHECK(r.exit_code != 0);
  const auto bad = shell(mpirun(2, "run '" + (std::filesystem::path(RDEA_SOURCE_DIR) / "tests/data/bad_studies/20_negative_std.json").string() +
                                       "' --no-figures"));
  CHECK(bad.exit_code == 2);
  const std::string needle = "/parameters/x1/std: must be > 0";
  const auto first = bad.output.find(needle);
  CHECK(first != std::string::npos);
  CHECK(bad.output.find(needle, first + 1) == std::string::npos);  // printed by rank 0 only
}

TEST_CASE("mpi: a study killed mid-run resumes under MPI to the uninterrupted result") {
  const auto dir = test::fresh_dir("mpi-kill");
  auto doc = test::linear_study(120, dir / "unused", 6);
  doc["model"]["cost_s"] = 0.01;
  test::write_text(dir / "study.json", doc.dump());
  const std::string study = (dir / "study.json").string();
  REQUIRE(test::run_rdea("run '" + study + "' --out '" + (dir / "ref").string() + "' --no-figures --progress none").exit_code == 0);
  const auto out = dir / "killed";
  const pid_t pid = start_mpi_job(study, out);
  // Wait for 20 results (progress, not time: a busy machine only waits longer), then kill the whole job.
  CHECK(test::wait_for_results(out / "journal.jsonl", 20, pid));
  kill_mpi_job(pid, out);
  // It was stopped part way: some results, not all.
  const std::string journal = test::read_text(out / "journal.jsonl");
  std::size_t results = 0;
  for (auto at = journal.find("\"ok\":"); at != std::string::npos; at = journal.find("\"ok\":", at + 1)) ++results;
  CHECK(results > 0);
  CHECK(results < 120);
  const auto resumed = shell(mpirun(2, "run '" + study + "' --out '" + out.string() + "' --resume --no-figures --progress none"));
  CAPTURE(resumed.output);
  REQUIRE(resumed.exit_code == 0);
  CHECK(same_bits(outputs(out), outputs(dir / "ref")));
}

TEST_CASE("mpi: a sweep runs every design point across the ranks, bitwise equal to the serial sweep") {
  const auto dir = test::fresh_dir("mpi-sweep");
  auto study = test::linear_study(120, dir / "unused", 9);
  study["sweep"] = {{"parameters", {{"/model/intercept", {0.0, 5.0, -2.0}}}}};
  test::write_text(dir / "study.json", study.dump());
  const std::string file = (dir / "study.json").string();
  const auto serial = test::run_rdea("run '" + file + "' --out '" + (dir / "s1").string() + "' --no-figures --progress none");
  CAPTURE(serial.output);
  REQUIRE(serial.exit_code == 0);
  const auto parallel = shell(mpirun(3, "run '" + file + "' --out '" + (dir / "s3").string() + "' --no-figures --progress none"));
  CAPTURE(parallel.output);
  REQUIRE(parallel.exit_code == 0);
  for (const char* point : {"point_000", "point_001", "point_002"}) {
    CAPTURE(point);
    CHECK(same_bits(outputs(dir / "s3" / point), outputs(dir / "s1" / point)));
  }
  CHECK(std::filesystem::exists(dir / "s3/summary.json"));
}

TEST_CASE("mpi: 5 SIGKILLs of the whole job at random moments, each resumed under MPI, give the uninterrupted result") {
  // Kill moments drawn by progress (seed fixed): after k results, k uniform in [5, 100] of 120,
  // plus a random 0-5 ms; all ranks and mpirun at once. However slow mpirun's start-up or the
  // machine, the kill lands inside the run. Each resume runs on 2 ranks and must end bitwise
  // equal to the serial reference.
  const auto dir = test::fresh_dir("mpi-kill-random");
  auto doc = test::linear_study(120, dir / "unused", 6);
  doc["model"]["cost_s"] = 0.005;
  doc["output"]["checkpoint_s"] = 0.05;
  test::write_text(dir / "study.json", doc.dump());
  const std::string study = (dir / "study.json").string();
  REQUIRE(test::run_rdea("run '" + study + "' --out '" + (dir / "ref").string() + "' --no-figures --progress none").exit_code == 0);
  std::mt19937_64 rng(20261214);
  std::uniform_int_distribution<std::size_t> after(5, 100);
  std::uniform_int_distribution<int> extra_us(0, 5000);
  int kills = 0;
  for (int attempt = 0; kills < 5 && attempt < 10; ++attempt) {
    CAPTURE(attempt);
    const auto out = dir / ("killed" + std::to_string(attempt));
    const pid_t pid = start_mpi_job(study, out);
    const std::size_t k = after(rng);
    CAPTURE(k);
    CHECK(test::wait_for_results(out / "journal.jsonl", k, pid));
    std::this_thread::sleep_for(std::chrono::microseconds(extra_us(rng)));
    if (!kill_mpi_job(pid, out)) continue;  // finished before the kill: not a trial
    ++kills;
    const auto resumed = shell(mpirun(2, "run '" + study + "' --out '" + out.string() + "' --resume --no-figures --progress none"));
    CAPTURE(resumed.output);
    REQUIRE(resumed.exit_code == 0);
    CHECK(same_bits(outputs(out), outputs(dir / "ref")));
  }
  CHECK(kills == 5);
}

TEST_CASE("mpi: a second SIGINT to rank 0 stops the realizations in flight on the other ranks, exit 130, resumable") {
  // Issue 43 item 3 under MPI: rank 0 sends each busy rank a halt; the rank stops its DEM
  // realization within a step and answers "halted"; the samples stay pending. Two realizations of
  // ~2e7 steps each (minutes even on an idle machine), one per worker rank; the signals are sent on
  // observed progress (both "started" lines, the first signal's message), never after a sleep.
  const auto dir = test::fresh_dir("mpi-halt");
  const nlohmann::json doc = {
      {"name", "mpi_halt"},
      {"seed", 1},
      {"sampler", {{"type", "mc"}, {"samples", 2}}},
      {"model", {{"type", "dem.ucs"}, {"particles", 600}, {"porosity", 0.45}, {"strain_rate", 0.005},
                 {"threads", 1}, {"cache_dir", (dir / "cache").string()}}},
      {"output", {{"figures", false}}}};
  test::write_text(dir / "study.json", doc.dump());
  const auto out = dir / "out";
  const auto log = dir / "log.txt";
  const pid_t pid = start_mpi_job((dir / "study.json").string(), out, log);
  const auto journal = out / "journal.jsonl";
  while (test::still_running(pid) && (test::read_text(journal).find("{\"s\":0}") == std::string::npos ||
                                      test::read_text(journal).find("{\"s\":1}") == std::string::npos)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const pid_t rank0 = rank0_of(out);
  REQUIRE(rank0 > 0);
  ::kill(rank0, SIGINT);
  while (test::still_running(pid) && test::read_text(log).find("Ctrl-C again to stop now") == std::string::npos) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const auto second = std::chrono::steady_clock::now();
  ::kill(rank0, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - second).count();
  const std::string output = test::read_text(log);
  CAPTURE(output);
  MESSAGE("the job ended " << seconds << " s after the second signal");
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 130);
  CHECK(seconds < 30.0);  // each realization alone needs minutes; the halt lands within a step
  CHECK(output.find("stopping the samples in flight now") != std::string::npos);
  CHECK(test::journal_results(journal) == 0);  // neither realization became a result or a failure
  kill_mpi_job(pid, out);                       // nothing is left (a no-op when all exited)
}
