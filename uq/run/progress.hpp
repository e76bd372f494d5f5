#pragma once
/// Progress of a study on stderr: a bar with rate and ETA on a terminal, plain lines otherwise.

#include <chrono>
#include <cstddef>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>

namespace rdea::uq {

enum class ProgressMode { automatic, bar, lines, none };

/// The mode named "auto", "bar", "lines" or "none" (the CLI's --progress, the Python module's
/// progress=); nullopt for any other name.
std::optional<ProgressMode> progress_mode_named(std::string_view name);

class Progress {
 public:
  /// `total` samples of which `already` were finished by earlier runs.
  Progress(std::size_t total, std::size_t already, ProgressMode mode, std::FILE* out = stderr);
  /// Called often (each ~100 ms); prints only when something is due. `running`: what a sample
  /// in flight says about itself (SampleProgress::line), shown after the counts.
  void update(std::size_t finished, std::size_t failed, const std::string& running = {});
  /// Final line.
  void finish(std::size_t finished, std::size_t failed);

 private:
  void print(std::size_t finished, std::size_t failed, bool final, const std::string& running = {});

  std::size_t total_, already_;
  ProgressMode mode_;
  std::FILE* out_;
  std::chrono::steady_clock::time_point start_, last_print_;
  std::size_t last_finished_ = 0;
};

}  // namespace rdea::uq
