#include "dem/cpu_idle.hpp"

#include "dem/env_flag.hpp"

#include <fstream>
#include <sstream>
#include <string>

#if defined(__linux__)
#include <sched.h>
#endif

namespace rdea::dem {

std::optional<CpuTimes> allowed_cpu_times() {
#if defined(__linux__)
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (sched_getaffinity(0, sizeof(allowed), &allowed) != 0) return std::nullopt;
  std::ifstream in("/proc/stat");
  if (!in) return std::nullopt;
  CpuTimes t;
  std::string line;
  while (std::getline(in, line)) {
    // "cpuN user nice system idle iowait irq softirq steal ..." (the first line, "cpu ", is the sum)
    if (line.size() < 4 || line.compare(0, 3, "cpu") != 0 || line[3] < '0' || line[3] > '9') continue;
    std::istringstream fields(line.substr(3));
    int cpu = -1;
    double v[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    fields >> cpu;
    for (double& x : v) fields >> x;
    if (!fields || cpu < 0 || cpu >= CPU_SETSIZE || !CPU_ISSET(cpu, &allowed)) continue;
    t.idle += v[3] + v[4];
    for (double x : v) t.total += x;
    ++t.cpus;
  }
  if (t.cpus == 0) return std::nullopt;
  return t;
#else
  return std::nullopt;
#endif
}

IdleProbe tuner_idle_probe() {
  if (env_flag("RDEA_DEM_NO_IDLE_CHECK")) return {};
  return allowed_cpu_times;
}

}  // namespace rdea::dem
