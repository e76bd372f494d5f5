// Faults a long study meets: SIGKILL at random moments, a full disk, an unwritable output
// directory, a damaged results.h5, a missing packing file and a second writer. Each must end
// with a clear error and leave what was already computed intact, and --resume must then give
// the results of an uninterrupted run. docs/reliability.md lists them.
#include <doctest/doctest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <random>
#include <sstream>
#include <thread>

#include "tests/support.hpp"
#include "uq/store/hdf5_file.hpp"
#include "uq/store/journal.hpp"

using namespace rdea;
namespace fs = std::filesystem;

namespace {

struct Child {
  pid_t pid = -1;
  fs::path log;
};

/// Starts `rdea ARGS...` with stdout and stderr in `log` (test::start_rdea; `file_limit`: a full disk).
Child start(const std::vector<std::string>& args, const fs::path& log, rlim_t file_limit = 0) {
  Child c{test::start_rdea(args, log, file_limit), log};
  REQUIRE(c.pid >= 0);
  return c;
}

/// Waits for the child; its exit code, or 128 + signal.
int finish(const Child& c) {
  int status = 0;
  ::waitpid(c.pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::vector<double> outputs_of(const fs::path& dir) {
  uq::Hdf5File f(dir / "results.h5", uq::Hdf5File::Mode::read_only);
  return f.read_doubles("/outputs/y");
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

fs::path write_study(const fs::path& dir, const std::string& name, std::size_t n, double cost_s) {
  auto study = test::linear_study(n, dir / name);
  study["model"]["cost_s"] = cost_s;
  study["execution"] = {{"samples_at_once", 2}};
  study["output"]["checkpoint_s"] = 0.05;  // results.h5 rewritten often: kills land in its writes too
  test::write_text(dir / (name + ".json"), study.dump());
  return dir / (name + ".json");
}

const std::vector<std::string> kQuiet = {"--no-figures", "--progress", "none"};

// AddressSanitizer's redzones and quarantine (up to 256 MB of freed memory) inflate RSS.
#if defined(__SANITIZE_ADDRESS__)
constexpr double kRssLimitMb = 1000.0;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr double kRssLimitMb = 1000.0;
#else
constexpr double kRssLimitMb = 200.0;
#endif
#else
constexpr double kRssLimitMb = 200.0;
#endif

std::vector<std::string> run_args(const fs::path& study, bool resume) {
  std::vector<std::string> a = {"run", study.string()};
  if (resume) a.push_back("--resume");
  a.insert(a.end(), kQuiet.begin(), kQuiet.end());
  return a;
}

}  // namespace

TEST_CASE("faults: the first Ctrl-C says it stops after the samples in flight, keeps every finished one and exits 130, and --resume completes") {
  const auto dir = test::fresh_dir("faults-sigint");
  const std::size_t n = 400;
  const auto reference = write_study(dir, "reference", n, 0.002);
  REQUIRE(finish(start(run_args(reference, false), dir / "reference.log")) == 0);
  const auto expected = outputs_of(dir / "reference");
  bool tried = false;
  for (int attempt = 0; !tried && attempt < 5; ++attempt) {
    const std::string name = "stopped" + std::to_string(attempt);
    const auto study = write_study(dir, name, n, 0.002);
    const Child child = start(run_args(study, false), dir / (name + ".log"));
    const bool progressed = test::wait_for_results(dir / name / "journal.jsonl", 10, child.pid);
    ::kill(child.pid, SIGINT);
    const int code = finish(child);
    if (!progressed || code == 0) continue;  // it had finished before the signal: not a trial
    tried = true;
    const std::string log = test::read_text(dir / (name + ".log"));
    INFO(log);
    CHECK(code == 130);
    CHECK(log.find("stopping after the samples in flight") != std::string::npos);
    CHECK(log.find("Ctrl-C again to stop now") != std::string::npos);
    const std::size_t kept = test::journal_results(dir / name / "journal.jsonl");
    CHECK(kept >= 10);
    CHECK(kept < n);
    REQUIRE(finish(start(run_args(study, true), dir / (name + "-resume.log"))) == 0);
    CHECK(same_bits(outputs_of(dir / name), expected));
  }
  CHECK(tried);
}

TEST_CASE("faults: 20 SIGKILLs at random moments, each followed by --resume, give the uninterrupted results") {
  // Kill moments drawn over the whole run by progress, not by the clock (seed fixed): after k
  // finished samples, k uniform in [0, 0.9 n] (k = 0: right after the start, often before the
  // journal exists), plus a random 0-3 ms so the kill lands anywhere between two results (a torn
  // journal line, results.h5 half written). A loaded machine only makes each wait longer. After
  // each kill `--resume` must finish with bitwise the outputs of the uninterrupted run.
  const auto dir = test::fresh_dir("faults-kill");
  const std::size_t n = 120;
  const auto reference = write_study(dir, "reference", n, 0.002);
  REQUIRE(finish(start(run_args(reference, false), dir / "reference.log")) == 0);
  const auto expected = outputs_of(dir / "reference");
  REQUIRE(expected.size() == n);

  std::mt19937_64 rng(20261213);
  std::uniform_int_distribution<std::size_t> after(0, 9 * n / 10);
  std::uniform_int_distribution<int> extra_us(0, 3000);
  int kills = 0, inside_run = 0;
  for (int attempt = 0; kills < 20 && attempt < 40; ++attempt) {
    CAPTURE(attempt);
    const std::string name = "killed" + std::to_string(attempt);
    const auto study = write_study(dir, name, n, 0.002);
    const std::size_t k = attempt < 2 ? 0 : after(rng);  // the first two: at the very start
    const Child child = start(run_args(study, false), dir / (name + ".log"));
    const bool progressed = test::wait_for_results(dir / name / "journal.jsonl", k, child.pid);
    std::this_thread::sleep_for(std::chrono::microseconds(extra_us(rng)));
    ::kill(child.pid, SIGKILL);
    if (finish(child) != 128 + SIGKILL) continue;  // it had already finished: not a trial
    ++kills;
    const std::size_t at_kill = test::journal_results(dir / name / "journal.jsonl");
    CAPTURE(k);
    CAPTURE(at_kill);
    CHECK(progressed);
    CHECK(at_kill >= k);
    inside_run += at_kill > 0 && at_kill < n ? 1 : 0;
    const Child resumed = start(run_args(study, true), dir / (name + "-resume.log"));
    const int resumed_code = finish(resumed);
    INFO(test::read_text(dir / (name + "-resume.log")));
    REQUIRE(resumed_code == 0);
    CHECK(same_bits(outputs_of(dir / name), expected));
    for (const auto& r : uq::Journal::read(dir / name / "journal.jsonl").records) CHECK(r.status == uq::SampleStatus::done);
  }
  CHECK(kills == 20);
  CHECK(inside_run >= 15);  // most kills land with some but not all samples journaled
}

TEST_CASE("faults: a full disk stops the run with the file named — resuming with space finishes it") {
  // RLIMIT_FSIZE of 48 KiB: the journal or results.h5 grows past it part way through.
  const auto dir = test::fresh_dir("faults-disk");
  const std::size_t n = 400;
  const auto reference = write_study(dir, "reference", n, 0.0);
  REQUIRE(finish(start(run_args(reference, false), dir / "reference.log")) == 0);
  const auto study = write_study(dir, "full", n, 0.0);
  const int code = finish(start(run_args(study, false), dir / "full.log", 48 * 1024));
  const std::string log = test::read_text(dir / "full.log");
  CAPTURE(log);
  CHECK(code != 0);
  CHECK(code < 128);  // an error exit, not a crash
  CHECK(log.find("File too large") != std::string::npos);
  CHECK((log.find("journal.jsonl") != std::string::npos || log.find("results.h5") != std::string::npos));
  // What was journaled before the disk filled is kept, and --resume completes it.
  const auto partial = uq::Journal::read(dir / "full" / "journal.jsonl");
  std::size_t done = 0;
  for (const auto& r : partial.records) done += r.status == uq::SampleStatus::done ? 1 : 0;
  CHECK(done > 0);
  CHECK(done < n);
  REQUIRE(finish(start(run_args(study, true), dir / "full-resume.log")) == 0);
  CHECK(same_bits(outputs_of(dir / "full"), outputs_of(dir / "reference")));
}

TEST_CASE("faults: an output directory that cannot be created or written is a clear I/O error (exit 1)") {
  const auto dir = test::fresh_dir("faults-readonly");
  auto study = test::linear_study(10, "/proc/rdea-cannot-write-here/out");
  test::write_text(dir / "study.json", study.dump());
  const int code = finish(start(run_args(dir / "study.json", false), dir / "proc.log"));
  const std::string log = test::read_text(dir / "proc.log");
  CAPTURE(log);
  CHECK(code == 1);
  CHECK(log.find("/proc/rdea-cannot-write-here/out") != std::string::npos);
  if (::geteuid() != 0) {  // permissions bind only non-root users
    fs::create_directories(dir / "ro");
    fs::permissions(dir / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    auto ro = test::linear_study(10, dir / "ro" / "out");
    test::write_text(dir / "ro.json", ro.dump());
    CHECK(finish(start(run_args(dir / "ro.json", false), dir / "ro.log")) == 1);
    fs::permissions(dir / "ro", fs::perms::owner_all);
  }
}

TEST_CASE("faults: a truncated or corrupted results.h5 is rebuilt from the journal by --resume") {
  const auto dir = test::fresh_dir("faults-h5");
  const auto study = write_study(dir, "study", 50, 0.0);
  REQUIRE(finish(start(run_args(study, false), dir / "first.log")) == 0);
  const auto expected = outputs_of(dir / "study");
  const auto h5 = dir / "study" / "results.h5";
  SUBCASE("truncated") { fs::resize_file(h5, fs::file_size(h5) / 3); }
  SUBCASE("corrupted") {
    std::fstream f(h5, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(0);
    f.write("garbage!", 8);  // the HDF5 signature
  }
  // Reading the damaged file is an error with HDF5's reason, not a crash.
  CHECK_THROWS(outputs_of(dir / "study"));
  const Child resumed = start(run_args(study, true), dir / "resume.log");
  const int code = finish(resumed);
  INFO(test::read_text(dir / "resume.log"));
  REQUIRE(code == 0);
  CHECK(same_bits(outputs_of(dir / "study"), expected));
}

TEST_CASE("faults: a missing packing file is refused before anything runs, naming the path") {
  const auto dir = test::fresh_dir("faults-packing");
  nlohmann::json study = {{"name", "missing_packing"},
                          {"seed", 1},
                          {"sampler", {{"type", "mc"}, {"samples", 2}}},
                          {"model", {{"type", "dem.ucs"}, {"packing_file", (dir / "no-such.geo").string()}}},
                          {"output", {{"dir", (dir / "out").string()}}}};
  test::write_text(dir / "study.json", study.dump());
  const int code = finish(start(run_args(dir / "study.json", false), dir / "log"));
  const std::string log = test::read_text(dir / "log");
  CAPTURE(log);
  CHECK(code == 2);
  CHECK(log.find("no-such.geo") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "out" / "journal.jsonl"));
}

TEST_CASE("faults: a second rdea run on a directory being written is refused by its lock — the first finishes intact") {
  const auto dir = test::fresh_dir("faults-lock");
  const auto reference = write_study(dir, "reference", 60, 0.0);
  REQUIRE(finish(start(run_args(reference, false), dir / "reference.log")) == 0);
  const auto study = write_study(dir, "busy", 60, 0.02);  // ~0.6 s on 2 threads
  const Child first = start(run_args(study, false), dir / "first.log");
  // The first run is frozen (SIGSTOP) once it has journaled a result, so it holds its lock while
  // the second tries, however slow the machine is; then it goes on and must finish intact.
  REQUIRE(test::wait_for_results(dir / "busy" / "journal.jsonl", 1, first.pid));
  REQUIRE(::kill(first.pid, SIGSTOP) == 0);
  for (bool resume : {false, true}) {
    CAPTURE(resume);
    const int code = finish(start(run_args(study, resume), dir / "second.log"));
    const std::string log = test::read_text(dir / "second.log");
    CAPTURE(log);
    CHECK(code == 2);
    CHECK((log.find("another rdea run") != std::string::npos || log.find("already holds a study") != std::string::npos));
  }
  REQUIRE(::kill(first.pid, SIGCONT) == 0);
  REQUIRE(finish(first) == 0);
  CHECK(same_bits(outputs_of(dir / "busy"), outputs_of(dir / "reference")));
}

namespace {
/// The partial_sums curves of a study's results.h5, all samples in a row.
std::vector<double> curves_of(const fs::path& study_dir) {
  uq::Hdf5File f(study_dir / "results.h5", uq::Hdf5File::Mode::read_only);
  return f.read_doubles("/series/partial_sums/values");
}
/// Samples the journal records as started more than once.
std::size_t reruns_in(const fs::path& journal) {
  std::size_t n = 0;
  for (const auto& r : uq::Journal::read(journal).records) n += r.evaluations > 1 ? 1 : 0;
  return n;
}
}  // namespace

TEST_CASE("faults: a deleted or truncated series.bin reruns exactly the samples whose curves it lost") {
  // Curves live in series.bin (the journal names where); a sample whose curve is gone becomes
  // pending again on --resume and reruns — its outputs are reproducible, so the results equal
  // the intact run's.
  const auto dir = test::fresh_dir("faults-series");
  const auto study = write_study(dir, "study", 40, 0.0);
  REQUIRE(finish(start(run_args(study, false), dir / "first.log")) == 0);
  const auto expected = outputs_of(dir / "study");
  const auto curves = [&] { return curves_of(dir / "study"); };
  const auto expected_curves = curves();
  const auto bin = dir / "study" / "series.bin";
  for (const bool remove : {false, true}) {
    CAPTURE(remove);
    if (remove) {
      fs::remove(bin);
    } else {
      fs::resize_file(bin, fs::file_size(bin) / 2);
    }
    REQUIRE(finish(start(run_args(study, true), dir / "resume.log")) == 0);
    CHECK(same_bits(outputs_of(dir / "study"), expected));
    CHECK(same_bits(curves(), expected_curves));
    CHECK(reruns_in(dir / "study" / "journal.jsonl") > 0);
  }
}

TEST_CASE("faults: a digit changed in the journal or a byte flipped in series.bin is caught by its checksum and rerun") {
  // Each result line holds the CRC-32 of its text and each curve block's CRC-32: a changed output
  // digit (still valid JSON) or a flipped byte of a curve must not reach results.h5; the sample
  // runs again and the results equal the intact run's. A journal written before the checksums
  // (no crc) still resumes as it is.
  const auto dir = test::fresh_dir("faults-checksum");
  const auto study = write_study(dir, "study", 30, 0.0);
  REQUIRE(finish(start(run_args(study, false), dir / "first.log")) == 0);
  const auto expected = outputs_of(dir / "study");
  const auto curves = [&] { return curves_of(dir / "study"); };
  const auto expected_curves = curves();
  const auto journal = dir / "study" / "journal.jsonl";
  const auto reruns = [&] { return reruns_in(journal); };
  {  // One digit of the 7th line's first output: 1 -> 2, or any other digit -> 1.
    std::string text = test::read_text(journal);
    std::size_t at = 0;
    for (int line = 0; line < 6; ++line) at = text.find('\n', at) + 1;
    const std::size_t out = text.find("\"out\":[", at) + 8;
    std::size_t digit = out;
    while (!std::isdigit(static_cast<unsigned char>(text[digit]))) ++digit;
    text[digit] = text[digit] == '1' ? '2' : '1';
    test::write_text(journal, text);
  }
  const auto log = dir / "resume1.log";
  REQUIRE(finish(start(run_args(study, true), log)) == 0);
  CHECK(test::read_text(log).find("does not match its checksum") != std::string::npos);
  CHECK(same_bits(outputs_of(dir / "study"), expected));
  CHECK(reruns() == 1);
  {  // One byte in the middle of series.bin.
    const auto bin = dir / "study" / "series.bin";
    std::string bytes = test::read_text(bin);
    bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x10);
    test::write_text(bin, bytes);
  }
  REQUIRE(finish(start(run_args(study, true), dir / "resume2.log")) == 0);
  CHECK(test::read_text(dir / "resume2.log").find("do not match their checksum") != std::string::npos);
  CHECK(same_bits(outputs_of(dir / "study"), expected));
  CHECK(same_bits(curves(), expected_curves));
  CHECK(reruns() == 2);
  {  // The same journal without its checksums (as written before them) resumes with nothing to run.
    std::string text = test::read_text(journal), plain;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
      nlohmann::json value = nlohmann::json::parse(line);
      if (value.is_object()) value.erase("crc");
      if (value.contains("series_at")) {
        for (auto& ref : value["series_at"]) ref.erase(2);
      }
      plain += value.dump() + "\n";
    }
    test::write_text(journal, plain);
  }
  REQUIRE(finish(start(run_args(study, true), dir / "resume3.log")) == 0);
  CHECK(same_bits(outputs_of(dir / "study"), expected));
  CHECK(reruns() == 2);
}

TEST_CASE("load: 100,000 samples of analytic.linear run in bounded memory, curves stay out of memory and the journal") {
  // Scalars: 8 bytes per output per sample are kept (exact percentiles and bootstraps need them);
  // curves go to series.bin and results.h5 row by row. Measured: 1.7 s, 91 MB peak (bench/load.sh).
  const auto dir = test::fresh_dir("load");
  auto study = test::linear_study(100'000, dir / "out");
  test::write_text(dir / "study.json", study.dump());
  REQUIRE(finish(start(run_args(dir / "study.json", false), dir / "log")) == 0);
  const auto summary = nlohmann::json::parse(test::read_text(dir / "out" / "summary.json"));
  CAPTURE(summary["execution"].dump());
  CHECK(summary["execution"]["peak_rss_mb"].get<double>() < kRssLimitMb);
  CHECK(outputs_of(dir / "out").size() == 100'000);
  // The journal names where each curve is instead of holding it.
  CHECK(test::read_text(dir / "out" / "journal.jsonl").find("\"series_at\"") != std::string::npos);
  CHECK(fs::file_size(dir / "out" / "series.bin") == 100'000 * 2 * sizeof(double));
}
