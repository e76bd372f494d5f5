#pragma once
/// The idle and total CPU time of the CPUs this process may run on (its affinity mask: what a
/// cluster scheduler's cpuset leaves it), for the thread tuner's check that extra threads would
/// find idle cores (thread_tuner.hpp).

#include <optional>

#include "dem/thread_tuner.hpp"

namespace rdea::dem {

/// Cumulative idle (idle + iowait) and total ticks of the allowed CPUs, from Linux' /proc/stat;
/// nothing where it cannot be read (another OS, no /proc).
std::optional<CpuTimes> allowed_cpu_times();

/// The thread tuner's probe of the CPUs: allowed_cpu_times, or none (every T-thread probe runs,
/// as before the check) when RDEA_DEM_NO_IDLE_CHECK is set to anything but "" or "0" — for tests
/// that must see the tuner switch on a loaded machine. Read at each scene's construction.
IdleProbe tuner_idle_probe();

}  // namespace rdea::dem
