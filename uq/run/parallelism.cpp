#include "uq/run/parallelism.hpp"

#include <sched.h>
#include <sys/resource.h>

#include <algorithm>
#include <thread>

#include "uq/study/study.hpp"

namespace rdea::uq {

unsigned available_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) == 0) return static_cast<unsigned>(std::max(1, CPU_COUNT(&set)));
  return std::max(1U, std::thread::hardware_concurrency());
}

unsigned Parallelism::threads_per_sample(std::size_t remaining) const {
  if (!automatic || !model_splits) return 1;
  const std::size_t running = std::max<std::size_t>(1, std::min(samples_at_once, remaining));
  return std::max(1U, static_cast<unsigned>(cores / running));
}

std::string Parallelism::describe(std::size_t samples) const {
  std::string text = std::to_string(samples_at_once) + (samples_at_once == 1 ? " sample" : " samples") +
                     " at once on " + std::to_string(cores) + (cores == 1 ? " core" : " cores") + ", " +
                     std::to_string(threads_per_sample(samples)) + " thread(s) per sample";
  if (!automatic) return text + " (execution.samples_at_once " + std::to_string(samples_at_once) + ")";
  text += " (automatic: samples side by side";
  if (model_splits) text += "; a sample takes the cores other samples leave idle";
  return text + ")";
}

Parallelism choose_parallelism(const Study& study, std::size_t pending, unsigned cores) {
  Parallelism p;
  p.cores = std::max(1U, cores);
  p.automatic = study.execution.samples_at_once == 0;
  p.model_splits = study.model && study.model->splits_samples();
  const std::size_t wanted = p.automatic ? p.cores : study.execution.samples_at_once;
  p.samples_at_once = std::max<std::size_t>(1, std::min(wanted, pending));
  return p;
}

double peak_rss_mb() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0.0;
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

}  // namespace rdea::uq
