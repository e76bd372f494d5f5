#include "uq/run/progress.hpp"

#include <unistd.h>

#include <string>

namespace rdea::uq {

std::optional<ProgressMode> progress_mode_named(std::string_view name) {
  if (name == "auto") return ProgressMode::automatic;
  if (name == "bar") return ProgressMode::bar;
  if (name == "lines") return ProgressMode::lines;
  if (name == "none") return ProgressMode::none;
  return std::nullopt;
}

namespace {
std::string clock_text(double seconds) {
  if (!(seconds >= 0) || seconds > 1e7) return "--:--";
  const auto s = static_cast<long>(seconds + 0.5);
  char buffer[32];
  if (s >= 3600) {
    std::snprintf(buffer, sizeof buffer, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  } else {
    std::snprintf(buffer, sizeof buffer, "%ld:%02ld", s / 60, s % 60);
  }
  return buffer;
}
}  // namespace

Progress::Progress(std::size_t total, std::size_t already, ProgressMode mode, std::FILE* out)
    : total_(total), already_(already), mode_(mode), out_(out) {
  if (mode_ == ProgressMode::automatic) mode_ = ::isatty(::fileno(out_)) ? ProgressMode::bar : ProgressMode::lines;
  start_ = last_print_ = std::chrono::steady_clock::now();
}

void Progress::update(std::size_t finished, std::size_t failed, const std::string& running) {
  if (mode_ == ProgressMode::none) return;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_print_).count();
  if (mode_ == ProgressMode::bar) {
    if (since < 0.2 && finished == last_finished_) return;
  } else {
    // Plain lines for logs: every 10 % or 30 s, whichever comes first, and not more than 1 per s.
    const std::size_t step = total_ / 10 > 0 ? total_ / 10 : 1;
    const bool tenth = finished / step != last_finished_ / step;
    if (!(tenth && since >= 1.0) && since < 30.0) return;
  }
  print(finished, failed, false, running);
}

void Progress::finish(std::size_t finished, std::size_t failed) {
  if (mode_ == ProgressMode::none) return;
  print(finished, failed, true);
}

void Progress::print(std::size_t finished, std::size_t failed, bool final, const std::string& running) {
  const auto now = std::chrono::steady_clock::now();
  last_print_ = now;
  last_finished_ = finished;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const std::size_t now_done = finished > already_ ? finished - already_ : 0;
  const double rate = elapsed > 0 ? static_cast<double>(now_done) / elapsed : 0.0;
  const double eta = rate > 0 ? static_cast<double>(total_ - finished) / rate : -1.0;
  const std::string failed_text = failed > 0 ? ", " + std::to_string(failed) + " failed" : "";
  const std::string running_text = final || running.empty() ? "" : " | " + running;
  if (mode_ == ProgressMode::bar) {
    constexpr int width = 30;
    const int filled = total_ > 0 ? static_cast<int>(width * finished / total_) : width;
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.append(static_cast<std::size_t>(width - filled), '.');
    std::fprintf(out_, "\r[%s] %zu/%zu%s  %.3g samples/s  %s %s%s\033[K", bar.c_str(), finished, total_,
                 failed_text.c_str(), rate, final ? "elapsed" : "ETA", clock_text(final ? elapsed : eta).c_str(),
                 running_text.c_str());
    if (final) std::fputc('\n', out_);
  } else {
    std::fprintf(out_, "rdea: %zu/%zu samples%s, %.3g samples/s, %s %s%s\n", finished, total_,
                 failed_text.c_str(), rate, final ? "elapsed" : "ETA", clock_text(final ? elapsed : eta).c_str(),
                 running_text.c_str());
  }
  std::fflush(out_);
}

}  // namespace rdea::uq
