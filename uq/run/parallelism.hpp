#pragma once
/// How a study's samples share this machine's cores (execution.samples_at_once), and what the process
/// may use: the cores of its affinity mask, its peak memory so far.

#include <cstddef>
#include <string>

namespace rdea::uq {

struct Study;

/// Peak resident memory of this process so far [MiB].
double peak_rss_mb();

/// Cores this process may run on (its CPU affinity mask; at least 1).
unsigned available_cores();

/// How a study's samples share the cores: `samples_at_once` workers, each sample given
/// threads_per_sample(remaining) threads. Automatic (execution.samples_at_once 0): as many samples side by
/// side as there are cores and samples — on a small machine that beats splitting one sample over
/// threads (docs/accuracy-cost.md) — and cores left idle (fewer samples than cores) go to the
/// samples of a model that splits_samples().
struct Parallelism {
  unsigned cores = 1;
  std::size_t samples_at_once = 1;
  bool automatic = false;
  bool model_splits = false;
  /// Threads for a sample started when `remaining` samples (it included) are still to start.
  [[nodiscard]] unsigned threads_per_sample(std::size_t remaining) const;
  /// One line: what was chosen and why.
  [[nodiscard]] std::string describe(std::size_t samples) const;
};
Parallelism choose_parallelism(const Study& study, std::size_t pending, unsigned cores);

}  // namespace rdea::uq
