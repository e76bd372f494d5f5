#include "apps/cli_support.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "apps/exit_codes.hpp"

namespace rdea::app {

namespace {

std::atomic<bool> g_stop{false}, g_stop_now{false};

static_assert(std::atomic<bool>::is_always_lock_free, "the interrupt handler needs a lock-free flag");

extern "C" void on_interrupt(int) {
  // Only async-signal-safe calls here: lock-free exchanges, write(2) and sigaction(2). A
  // paper-size sample runs for minutes, so say at once what each Ctrl-C does.
  static constexpr char kFirst[] =
      "\nrdea: stopping after the samples in flight (every finished sample is kept; --resume continues); "
      "Ctrl-C again to stop now (the samples in flight too)\n";
  static constexpr char kSecond[] =
      "\nrdea: stopping the samples in flight now (they stay pending: --resume runs them again); Ctrl-C once more "
      "kills\n";
  if (!g_stop.exchange(true)) {
    [[maybe_unused]] const ssize_t written = ::write(STDERR_FILENO, kFirst, sizeof kFirst - 1);
  } else if (!g_stop_now.exchange(true)) {
    [[maybe_unused]] const ssize_t written = ::write(STDERR_FILENO, kSecond, sizeof kSecond - 1);
    // A third signal takes the default action: killed, the journal still intact (append-only).
    struct sigaction fallback {};
    fallback.sa_handler = SIG_DFL;
    sigemptyset(&fallback.sa_mask);
    sigaction(SIGINT, &fallback, nullptr);
    sigaction(SIGTERM, &fallback, nullptr);
  }
}

/// First Ctrl-C (or SIGTERM): say so, finish the samples in flight, write the results, exit 130.
/// A second one stops the samples in flight too (a DEM realization within a step; they stay
/// pending), writes the results and exits 130; a third kills. Nothing finished is lost either way.
void install_interrupt_handler() {
  struct sigaction action {};
  action.sa_handler = on_interrupt;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

}  // namespace

uq::RunOptions interactive_options(const CliArgs& args) {
  install_interrupt_handler();
  uq::RunOptions options;
  options.resume = args.resume;
  options.retry_failed = args.retry_failed;
  options.stop = &g_stop;
  options.stop_now = &g_stop_now;
  if (args.max_wall > 0) {
    options.deadline = std::chrono::steady_clock::now() +
                       std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(args.max_wall));
  }
  options.progress = uq::progress_mode_named(args.progress).value_or(uq::ProgressMode::automatic);  // CLI11 checked it
  return options;
}

int exit_code_of(uq::RunEnd end) {
  switch (end) {
    case uq::RunEnd::aborted: return aborted;
    case uq::RunEnd::interrupted: return interrupted;
    case uq::RunEnd::all_failed: return all_failed;
    case uq::RunEnd::finished: return ok;
  }
  return ok;
}

int report_input_error(const uq::InputError& e, const std::string& source) {
  std::fprintf(stderr, "rdea: %s: %zu problem%s:\n", source.c_str(), e.issues().size(),
               e.issues().size() == 1 ? "" : "s");
  for (const auto& issue : e.issues()) {
    std::fprintf(stderr, "  %s: %s\n", issue.path.empty() ? "/" : issue.path.c_str(), issue.message.c_str());
  }
  return bad_input;
}

void write_figures(const std::filesystem::path& dir, std::string_view script_name) {
  const std::filesystem::path script = std::filesystem::path(RDEA_SOURCE_DIR) / "scripts" / script_name;
  const char* python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  if (!std::filesystem::exists(script)) {
    std::fprintf(stderr, "rdea: warning: no figures: %s not found\n", script.c_str());
    return;
  }
  const std::string command = std::string(python) + " '" + script.string() + "' '" + dir.string() + "'";
  if (std::system(command.c_str()) != 0) {
    std::fprintf(stderr, "rdea: warning: figures were not written (install python3-matplotlib python3-h5py, "
                         "then run: %s)\n", command.c_str());
  }
}

}  // namespace rdea::app
