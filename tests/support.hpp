#pragma once
/// Helpers shared by the test suites: temporary directories, running the rdea binary, small
/// studies of the analytic model.

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include <array>
#include <cstdio>
#include <filesystem>
#include <csignal>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rdea::test {

/// A fresh, empty directory under the build tree, named after the test.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::path(RDEA_TEST_TMP) / (name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

struct CommandResult {
  int exit_code = -1;
  std::string output;  ///< stdout and stderr together
};

/// Runs `rdea ARGS` (in directory `cwd` if not empty) and captures its output and exit code.
inline CommandResult run_rdea_in(const std::filesystem::path& cwd, const std::string& args) {
  const std::string command =
      (cwd.empty() ? std::string() : "cd '" + cwd.string() + "' && ") + std::string(RDEA_EXE) + " " + args + " 2>&1";
  CommandResult result;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

/// Starts `rdea ARGS...` as a child process; returns its pid (-1 if fork failed). For tests that
/// kill it part way. Its stdout and stderr go to `log` (empty: discarded); `file_limit` > 0 caps
/// the size of any file it writes (RLIMIT_FSIZE, as on a full disk). SIGXFSZ is left at its
/// default action: rdea itself must ignore it so that writes past the limit fail with EFBIG (the
/// harness used to ignore it, which hid rdea's death by SIGXFSZ).
inline pid_t start_rdea(const std::vector<std::string>& args, const std::filesystem::path& log = {},
                        rlim_t file_limit = 0) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = log.empty() ? ::open("/dev/null", O_WRONLY) : ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    if (file_limit > 0) {
      ::signal(SIGXFSZ, SIG_DFL);
      const rlimit limit{file_limit, file_limit};
      ::setrlimit(RLIMIT_FSIZE, &limit);
    }
    std::vector<char*> argv{const_cast<char*>(RDEA_EXE)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(RDEA_EXE, argv.data());
    ::_exit(127);
  }
  return pid;
}

/// Runs `rdea ARGS` in the current directory.
inline CommandResult run_rdea(const std::string& args) { return run_rdea_in({}, args); }

/// Result lines of a journal written so far (start lines are {"s": i}; result lines carry "ok");
/// a last line without its newline is still being written and does not count. 0 if no journal.
inline std::size_t journal_results(const std::filesystem::path& journal) {
  std::ifstream in(journal, std::ios::binary);
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    if (in.eof()) break;  // torn: no newline yet
    n += line.find("\"ok\":") != std::string::npos ? 1 : 0;
  }
  return n;
}

/// True while child process `pid` has not exited. Does not reap it (WNOWAIT), so the caller's
/// waitpid still gets its status.
inline bool still_running(pid_t pid) {
  siginfo_t info{};
  info.si_pid = 0;
  if (::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) != 0) return false;
  return info.si_pid == 0;
}

/// Waits until `journal` holds at least `results` result lines, or the child `pid` has ended.
/// Progress, not time, decides: on a busy machine it simply waits longer (ctest's timeout bounds
/// a real hang). True if the progress was seen while the child was still running.
inline bool wait_for_results(const std::filesystem::path& journal, std::size_t results, pid_t pid) {
  while (still_running(pid)) {
    if (journal_results(journal) >= results) return still_running(pid);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

/// A linear-model study y = a + Σ bᵢ xᵢ with normal inputs: closed-form mean and variance.
inline nlohmann::json linear_study(std::size_t samples, const std::filesystem::path& out_dir,
                                   std::uint64_t seed = 12345) {
  nlohmann::json study = {
      {"name", "linear"},
      {"seed", seed},
      {"parameters",
       {{"x1", {{"type", "normal"}, {"mean", 1.0}, {"std", 2.0}}},
        {"x2", {{"type", "uniform"}, {"lower", 0.0}, {"upper", 3.0}}}}},
      {"sampler", {{"type", "mc"}, {"samples", samples}}},
      {"model", {{"type", "analytic.linear"}, {"intercept", 0.5}, {"coefficients", {{"x1", 1.5}, {"x2", -2.0}}}}},
      {"output", {{"dir", out_dir.string()}, {"figures", false}}}};
  return study;
}

}  // namespace rdea::test
