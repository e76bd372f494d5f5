// Files rdea writes under hostile conditions (issue 43): a symlink planted at a name it writes, a
// file-size limit with SIGXFSZ at its default action, a full file system (a small tmpfs where
// mounting is allowed), a SIGKILL during a re-export, a tampered calibration journal, and the
// limits checked before a run (the all-pairs correlation, duplicate /calibration/write names).
// Each must end with a clear error or a complete file — never a truncated one left as if whole,
// nor a write through the link. docs/reliability.md lists them; scripts/probe.sh replays them.
#include <doctest/doctest.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/inotify.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <functional>
#include <map>
#include <new>
#include <optional>
#include <span>
#include <sstream>

#include "tests/support.hpp"
#include "uq/store/results.hpp"

using namespace rdea;
namespace fs = std::filesystem;

namespace {
namespace safe_write {

/// `rdea ARGS` in a child with stdout and stderr in `log`; `file_limit` > 0: RLIMIT_FSIZE with
/// SIGXFSZ at its default action (set explicitly: an ignored signal would be inherited from
/// the test's parent and hide the bug). Returns the pid.
pid_t spawn(const std::vector<std::string>& args, const fs::path& log, rlim_t file_limit = 0) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::signal(SIGXFSZ, SIG_DFL);
    if (file_limit > 0) {
      const rlimit limit{file_limit, file_limit};
      ::setrlimit(RLIMIT_FSIZE, &limit);
    }
    // RDEA_TEST_EXE: another binary (an older build) to see these cases fail before their fix.
    const char* exe = std::getenv("RDEA_TEST_EXE") != nullptr ? std::getenv("RDEA_TEST_EXE") : RDEA_EXE;
    std::vector<char*> argv{const_cast<char*>(exe)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(exe, argv.data());
    ::_exit(127);
  }
  return pid;
}

/// Its exit code, or 128 + the signal that ended it.
int wait_for(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

int exit_of(const std::vector<std::string>& args, const fs::path& log, rlim_t file_limit = 0) {
  return wait_for(spawn(args, log, file_limit));
}

/// A study of `n` samples (analytic.linear: one scalar and a curve per sample) with its JSON file.
fs::path study_file(const fs::path& dir, const std::string& name, std::size_t n) {
  const auto study = test::linear_study(n, dir / name);
  test::write_text(dir / (name + ".json"), study.dump());
  return dir / (name + ".json");
}

std::vector<std::string> run_args(const fs::path& study) { return {"run", study.string(), "--no-figures", "--progress", "none"}; }

/// Every regular file under `dir` (relative path → contents) but temporaries (".NAME.tmp", which a
/// killed write leaves and the next one replaces): a whole export compared at once.
std::map<std::string, std::string> tree(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() != ".tmp") {
      files[fs::relative(e.path(), dir).string()] = test::read_text(e.path());
    }
  }
  return files;
}

/// A tmpfs of `bytes` mounted at `dir` while it lives (root with CAP_SYS_ADMIN only); empty if
/// mounting is not allowed here.
class SmallDisk {
 public:
  static std::optional<SmallDisk> mount(const fs::path& dir, std::size_t bytes) {
    fs::create_directories(dir);
    const std::string options = "size=" + std::to_string(bytes);
    if (::mount("tmpfs", dir.c_str(), "tmpfs", 0, options.c_str()) != 0) return std::nullopt;
    return SmallDisk(dir);
  }
  SmallDisk(SmallDisk&& other) noexcept : dir_(std::move(other.dir_)) { other.dir_.clear(); }
  SmallDisk& operator=(SmallDisk&&) = delete;
  SmallDisk(const SmallDisk&) = delete;
  SmallDisk& operator=(const SmallDisk&) = delete;
  ~SmallDisk() {
    if (!dir_.empty()) ::umount2(dir_.c_str(), MNT_DETACH);
  }

 private:
  explicit SmallDisk(fs::path dir) : dir_(std::move(dir)) {}
  fs::path dir_;
};

/// A file outside the output directory that a planted symlink points to; it must never change.
fs::path victim(const fs::path& dir) {
  test::write_text(dir / "victim.txt", "not rdea's\n");
  return dir / "victim.txt";
}

/// No ".NAME.tmp" left under `dir` (a failed or finished write removes or renames its temporary).
bool no_temporaries(const fs::path& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().extension() == ".tmp") return false;
  }
  return true;
}

}  // namespace safe_write
}  // namespace

using namespace safe_write;

TEST_CASE("safe writes: a symlink planted at series.bin or journal.jsonl is refused, naming it — one at summary.json is replaced, never written through") {
  // Before: `run` wrote the curves through a series.bin symlink into the file it pointed to.
  const auto dir = test::fresh_dir("safe-symlink-run");
  const auto target = victim(dir);
  for (const char* name : {"series.bin", "journal.jsonl"}) {
    const std::string study = std::string("s_") + name;
    const auto file = study_file(dir, study, 20);
    fs::create_directories(dir / study);
    fs::create_symlink(name == std::string("journal.jsonl") ? dir / "absent.txt" : target, dir / study / name);
    const int code = exit_of(run_args(file), dir / (study + ".log"));
    const std::string log = test::read_text(dir / (study + ".log"));
    CAPTURE(log);
    CHECK(code == 1);
    CHECK(log.find((dir / study / name).string()) != std::string::npos);
    CHECK(log.find("symbolic link") != std::string::npos);
    CHECK(test::read_text(target) == "not rdea's\n");
    CHECK_FALSE(fs::exists(dir / "absent.txt"));  // nothing created through a dangling link
  }
  const auto file = study_file(dir, "summary", 20);
  fs::create_directories(dir / "summary");
  fs::create_symlink(target, dir / "summary" / "summary.json");
  REQUIRE(exit_of(run_args(file), dir / "summary.log") == 0);
  CHECK(test::read_text(target) == "not rdea's\n");
  CHECK_FALSE(fs::is_symlink(dir / "summary" / "summary.json"));
  CHECK(nlohmann::json::parse(test::read_text(dir / "summary" / "summary.json"))["n_done"] == 20);
}

TEST_CASE("safe writes: rdea export replaces a symlink planted at csv/samples.csv instead of writing through it") {
  const auto dir = test::fresh_dir("safe-symlink-export");
  const auto target = victim(dir);
  REQUIRE(exit_of(run_args(study_file(dir, "study", 20)), dir / "run.log") == 0);
  fs::create_directories(dir / "study" / "csv");
  fs::create_symlink(target, dir / "study" / "csv" / "samples.csv");
  REQUIRE(exit_of({"export", (dir / "study").string(), "--csv"}, dir / "export.log") == 0);
  CHECK(test::read_text(target) == "not rdea's\n");
  CHECK_FALSE(fs::is_symlink(dir / "study" / "csv" / "samples.csv"));
  CHECK(test::read_text(dir / "study" / "csv" / "samples.csv").rfind("index,status,seed,", 0) == 0);
  // The csv directory itself a link (to a directory outside): refused, nothing written there.
  fs::create_directories(dir / "elsewhere");
  fs::remove_all(dir / "study" / "csv");
  fs::create_directory_symlink(dir / "elsewhere", dir / "study" / "csv");
  CHECK(exit_of({"export", (dir / "study").string(), "--csv"}, dir / "linked.log") == 1);
  CHECK(test::read_text(dir / "linked.log").find("is a symbolic link") != std::string::npos);
  CHECK(fs::is_empty(dir / "elsewhere"));
}

namespace {
namespace safe_write {
/// A quick calibration of analytic.linear's intercept to a mean of 3 (one parameter: cobyla).
nlohmann::json calibration_study(const fs::path& out, const std::vector<std::string>& write = {}) {
  auto study = test::linear_study(20, out);
  study["calibration"] = {{"sample", "realizations"}, {"stop", "point"}, {"parameters", {{{"pointer", "/model/intercept"}, {"lower", -10.0}, {"upper", 10.0}}}},
                          {"targets", {{{"output", "y"}, {"value", 3.0}, {"tolerance", 1e-3}}}},
                          {"max_evaluations", 12},
                          {"write", write}};
  return study;
}
/// The journal's lines without their wall times (and so their checksums): what an evaluation run
/// again reproduces.
std::string without_wall_time(const std::string& journal) {
  std::istringstream in(journal);
  std::string out;
  for (std::string line; std::getline(in, line);) {
    nlohmann::json value = nlohmann::json::parse(line);
    value.erase("wall_s");
    value.erase("crc");
    out += value.dump() + "\n";
  }
  return out;
}
std::vector<std::string> calibrate_args(const fs::path& study, bool resume = false) {
  std::vector<std::string> a{"calibrate", study.string(), "--no-figures", "--progress", "none"};
  if (resume) a.push_back("--resume");
  return a;
}
}  // namespace safe_write
}  // namespace

TEST_CASE("safe writes: rdea calibrate replaces a symlink planted at evaluations.csv instead of writing through it") {
  const auto dir = test::fresh_dir("safe-symlink-calibrate");
  const auto target = victim(dir);
  test::write_text(dir / "cal.json", calibration_study(dir / "cal").dump());
  fs::create_directories(dir / "cal");
  fs::create_symlink(target, dir / "cal" / "evaluations.csv");
  const int code = exit_of(calibrate_args(dir / "cal.json"), dir / "cal.log");
  CAPTURE(test::read_text(dir / "cal.log"));
  REQUIRE(code == 0);
  CHECK(test::read_text(target) == "not rdea's\n");
  CHECK_FALSE(fs::is_symlink(dir / "cal" / "evaluations.csv"));
  CHECK(test::read_text(dir / "cal" / "evaluations.csv").rfind("evaluation,phase", 0) == 0);
}

TEST_CASE("safe writes: two /calibration/write files with one basename are refused at validation, naming the JSON path") {
  // Before: both were written to DIR/calibrated/s.json, the second over the first.
  const auto dir = test::fresh_dir("safe-calibration-names");
  for (const char* sub : {"a", "b"}) test::write_text(dir / sub / "s.json", test::linear_study(5, dir / "x").dump());
  const auto study = calibration_study(dir / "cal", {(dir / "a" / "s.json").string(), (dir / "b" / "s.json").string()});
  test::write_text(dir / "cal.json", study.dump());
  const int code = exit_of({"validate", (dir / "cal.json").string()}, dir / "validate.log");
  const std::string log = test::read_text(dir / "validate.log");
  CAPTURE(log);
  CHECK(code == 2);
  CHECK(log.find("/calibration/write/1") != std::string::npos);
  CHECK(log.find("calibrated/s.json") != std::string::npos);
}

TEST_CASE("safe writes: under a file-size limit run and export exit 1 'cannot write' (not SIGXFSZ), keeping the last complete files") {
  // Before: the process died by SIGXFSZ (exit 153) part way through a write.
  const auto dir = test::fresh_dir("safe-sigxfsz");
  const auto file = study_file(dir, "study", 2000);
  int code = exit_of(run_args(file), dir / "run.log", 64 * 1024);
  std::string log = test::read_text(dir / "run.log");
  CAPTURE(log);
  CHECK(code == 1);
  CHECK(log.find("cannot write") != std::string::npos);
  CHECK(log.find("File too large") != std::string::npos);
  REQUIRE(exit_of({"run", file.string(), "--resume", "--no-figures", "--progress", "none"}, dir / "resume.log") == 0);
  REQUIRE(exit_of({"export", (dir / "study").string(), "--csv"}, dir / "export.log") == 0);
  const auto before = tree(dir / "study" / "csv");
  REQUIRE(before.at("samples.csv").size() > 64 * 1024);
  code = exit_of({"export", (dir / "study").string(), "--csv"}, dir / "limited.log", 32 * 1024);
  log = test::read_text(dir / "limited.log");
  CHECK(code == 1);
  CHECK(log.find("cannot write") != std::string::npos);
  CHECK(log.find("samples.csv") != std::string::npos);
  CHECK(tree(dir / "study" / "csv") == before);
  CHECK(no_temporaries(dir / "study" / "csv"));
}

TEST_CASE("safe writes: an export onto a full file system exits 1 and leaves no truncated file, nor a previous export changed") {
  // A small tmpfs where this process may mount one (root in a container); elsewhere the file-size
  // limit of the case above stands in for it. Before: exit 0, "csv: X", samples.csv cut mid-row.
  const auto dir = test::fresh_dir("safe-full-disk");
  REQUIRE(exit_of(run_args(study_file(dir, "study", 4000)), dir / "run.log") == 0);
  REQUIRE(exit_of({"export", (dir / "study").string(), "--csv", "--to", (dir / "probe").string()}, dir / "probe.log") == 0);
  std::size_t bytes = 0;
  for (const auto& [name, text] : tree(dir / "probe")) bytes += text.size();
  REQUIRE(bytes > 256 * 1024);
  // Room for one export and a half (and the files' last pages): one fits, two do not.
  auto disk = SmallDisk::mount(dir / "disk", bytes * 3 / 2 + 32 * 1024);
  if (!disk) {
    MESSAGE("tmpfs cannot be mounted here; the full disk is covered by the RLIMIT_FSIZE case");
    return;
  }
  const auto to = dir / "disk" / "csv";
  const auto export_to = [&](const std::string& log) {
    return exit_of({"export", (dir / "study").string(), "--csv", "--to", to.string()}, dir / log);
  };
  test::write_text(dir / "disk" / "ballast", std::string(bytes, 'x'));  // half an export free
  CHECK(export_to("full.log") == 1);
  std::string log = test::read_text(dir / "full.log");
  CAPTURE(log);
  CHECK(log.find("No space left on device") != std::string::npos);
  CHECK(log.find("csv: ") == std::string::npos);
  CHECK_FALSE(fs::exists(to / "samples.csv"));  // nothing half-written under a final name
  CHECK(no_temporaries(to));
  fs::remove(dir / "disk" / "ballast");
  REQUIRE(export_to("first.log") == 0);
  const auto before = tree(to);
  CHECK(before == tree(dir / "probe"));
  CHECK(export_to("again.log") == 1);  // its temporaries do not fit beside the first export
  log = test::read_text(dir / "again.log");
  CHECK(log.find("No space left on device") != std::string::npos);
  CHECK(tree(to) == before);
  CHECK(no_temporaries(to));
}

TEST_CASE("safe writes: a SIGKILL during a re-export leaves the previous complete export") {
  // The kill is triggered by the export's first write into the csv directory (inotify), not by a
  // clock: before, that write truncated samples.csv in place.
  const auto dir = test::fresh_dir("safe-kill-export");
  REQUIRE(exit_of(run_args(study_file(dir, "study", 20000)), dir / "run.log") == 0);
  REQUIRE(exit_of({"export", (dir / "study").string(), "--csv"}, dir / "first.log") == 0);
  const auto csv = dir / "study" / "csv";
  const auto before = tree(csv);
  bool tried = false;
  for (int attempt = 0; attempt < 5 && !tried; ++attempt) {
    const int watch = ::inotify_init1(IN_CLOEXEC);
    REQUIRE(watch >= 0);
    REQUIRE(::inotify_add_watch(watch, csv.c_str(), IN_MODIFY) >= 0);
    const pid_t pid = spawn({"export", (dir / "study").string(), "--csv"}, dir / "killed.log");
    alignas(inotify_event) char events[4096];
    pollfd ready{watch, POLLIN, 0};
    REQUIRE(::poll(&ready, 1, 300000) == 1);  // until the export writes (the bound: a real hang)
    REQUIRE(::read(watch, events, sizeof events) > 0);
    ::kill(pid, SIGKILL);
    ::close(watch);
    tried = wait_for(pid) == 128 + SIGKILL;  // it may have finished first: not a trial
    CHECK(tree(csv) == before);
  }
  CHECK(tried);
}

TEST_CASE("safe writes: a calibration journal line changed on disk or without its crc is not used — an old journal without any resumes as it is") {
  const auto dir = test::fresh_dir("safe-calibration-journal");
  test::write_text(dir / "cal.json", calibration_study(dir / "cal").dump());
  REQUIRE(exit_of(calibrate_args(dir / "cal.json"), dir / "first.log") == 0);
  const auto journal = dir / "cal" / "calibration.jsonl";
  const std::string intact = test::read_text(journal);
  const auto best = [&] { return nlohmann::json::parse(test::read_text(dir / "cal" / "calibration.json"))["best"]; };
  const auto expected = best();
  std::vector<std::string> lines;
  {
    std::istringstream in(intact);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  REQUIRE(lines.size() > 4);
  const auto rewrite = [&](std::size_t at, const std::function<void(nlohmann::json&)>& change) {
    std::string text;
    for (std::size_t n = 0; n < lines.size(); ++n) {
      nlohmann::json value = nlohmann::json::parse(lines[n]);
      if (n == at || (at == 0 && n > 0)) change(value);
      text += value.dump() + "\n";
    }
    test::write_text(journal, text);
  };
  SUBCASE("an objective changed (still valid JSON)") {
    rewrite(3, [](nlohmann::json& v) { v["objective"] = v["objective"].get<double>() * 0.5 - 1.0; });
  }
  SUBCASE("its crc key removed") {
    rewrite(3, [](nlohmann::json& v) { v.erase("crc"); });
  }
  const int code = exit_of(calibrate_args(dir / "cal.json", true), dir / "resume.log");
  const std::string log = test::read_text(dir / "resume.log");
  CAPTURE(log);
  REQUIRE(code == 0);
  CHECK(log.find("line 4 of '" + journal.string() + "' does not match its checksum") != std::string::npos);
  CHECK(best() == expected);
  CHECK(without_wall_time(test::read_text(journal)) == without_wall_time(intact));  // evaluations 2... ran again
  // Written before the checksums (no evaluation line has one): replayed as it is, nothing reruns.
  rewrite(0, [](nlohmann::json& v) { v.erase("crc"); });
  const std::string old = test::read_text(journal);
  REQUIRE(exit_of(calibrate_args(dir / "cal.json", true), dir / "old.log") == 0);
  CHECK(test::read_text(dir / "old.log").find("checksum") == std::string::npos);
  CHECK(test::read_text(journal) == old);
  CHECK(best() == expected);
}

TEST_CASE("limits: an all-pairs correlation over too many variables is refused before the run, naming /statistics/K and the limit") {
  // Before: 1,500 parameters took 2.8 GB and wrote a 417 MB summary.json; 2,500 aborted with an
  // uncaught std::bad_alloc after every sample had run.
  const auto dir = test::fresh_dir("limits-correlation");
  auto study = test::linear_study(5, dir / "out");
  for (int k = 0; k < 320; ++k) {
    const std::string name = "p" + std::to_string(k);
    study["parameters"][name] = {{"type", "uniform"}, {"lower", 0.0}, {"upper", 1.0}};
    study["model"]["coefficients"][name] = 1.0;
  }
  study["statistics"] = {{{"type", "moments"}}, {{"type", "correlation"}}};
  test::write_text(dir / "wide.json", study.dump());
  const int code = exit_of({"validate", (dir / "wide.json").string()}, dir / "wide.log");
  const std::string log = test::read_text(dir / "wide.log");
  CAPTURE(log);
  CHECK(code == 2);
  CHECK(log.find("/statistics/1") != std::string::npos);
  CHECK(log.find("pairs, above the limit of 50000") != std::string::npos);
  CHECK(log.find("\"variables\"") != std::string::npos);
  study["statistics"][1]["variables"] = {"y", "x1", "p0"};
  test::write_text(dir / "chosen.json", study.dump());
  CHECK(exit_of({"validate", (dir / "chosen.json").string()}, dir / "chosen.log") == 0);
}

namespace {
namespace safe_write {
/// A statistic that runs out of memory, as the all-pairs correlation did at 2,500 variables.
class Exhausting final : public uq::Statistic {
 public:
  [[nodiscard]] nlohmann::json compute(std::span<const double>) const override { throw std::bad_alloc(); }
};
}  // namespace safe_write
}  // namespace

TEST_CASE("limits: std::bad_alloc in a summary statistic is a runtime error saying what is kept, not an abort") {
  uq::SampleRecord r;
  r.index = 0;
  r.status = uq::SampleStatus::done;
  r.scalars = {1.0};
  const Exhausting statistic;
  CHECK_THROWS_WITH_AS(uq::summarize("s", {}, {{"y", uq::OutputKind::scalar, "1", ""}}, {r}, {&statistic}),
                       doctest::Contains("not enough memory for the summary statistics"), std::runtime_error);
}
