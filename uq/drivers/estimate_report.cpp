#include "uq/drivers/estimate_report.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "uq/store/results.hpp"

namespace rdea::uq {

namespace {

// The machine's memory: a study predicted above it would swap or be killed part way.
void warn_about_memory(double memory_mb) {
  const double machine_mb = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGE_SIZE)) /
                            (1024.0 * 1024.0);
  if (machine_mb > 0 && memory_mb > 0.8 * machine_mb) {
    std::printf("warning: %.0f MB is %s this machine's %.0f MB of memory: run fewer samples (--samples, or split the "
                "study), fewer at once (--samples-at-once) or smaller ones\n",
                memory_mb, memory_mb > machine_mb ? "more than" : "over 80 % of", machine_mb);
  }
}

}  // namespace

int report_estimates(const std::vector<EstimatePart>& parts, const std::optional<std::string>& sweep_dir) {
  double wall = 0, memory = 0, probing = 0;
  std::printf("estimate on this machine (%u cores):\n", parts.front().second.parallel.cores);
  for (const auto& [dir, e] : parts) {
    std::filesystem::create_directories(dir);
    write_summary_json(estimate_path(dir), e.to_json());
    std::printf("  %s: %zu samples, %s; %s per sample; %s, %.0f MB\n    cost probe: %s\n", e.name.c_str(), e.samples,
                e.parallel.describe(e.samples).c_str(), format_duration(e.seconds_per_sample).c_str(),
                format_duration(e.wall_s()).c_str(), e.memory_mb(), e.method.c_str());
    wall += e.wall_s();
    memory = std::max(memory, e.memory_mb());
    probing += e.probe_s;
  }
  std::printf("predicted: %s wall time, %.0f MB peak memory (the cost probe took %s)\n", format_duration(wall).c_str(),
              memory, format_duration(probing).c_str());
  warn_about_memory(memory);
  if (sweep_dir) {
    write_summary_json(estimate_path(*sweep_dir),
                       {{"predicted_wall_s", wall}, {"predicted_memory_mb", memory}, {"points", parts.size()}});
  }
  std::printf("kept in %s; the next `rdea run` of this study compares it with what happens\n",
              estimate_path(sweep_dir ? std::filesystem::path(*sweep_dir) : std::filesystem::path(parts.front().first)).c_str());
  return 0;
}

}  // namespace rdea::uq
