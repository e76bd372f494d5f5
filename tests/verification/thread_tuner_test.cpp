// The thread tuner (dem/thread_tuner.hpp) on made-up step times: it must keep the faster of T
// threads and one within 10 % of the better fixed choice, whatever the ratio, and follow a change
// of conditions (a competing job starting or ending). The bitwise equality of the results for
// any thread count, which lets it switch between steps, is tested on whole realizations in
// tests/verification/ucs_cost_test.cpp.
#include <doctest/doctest.h>

#include <algorithm>
#include <functional>

#include "dem/cpu_idle.hpp"
#include "dem/thread_tuner.hpp"

using rdea::dem::CpuTimes;
using rdea::dem::ThreadTuner;

namespace {

/// Steps a tuner through `steps` steps whose time is step_time(threads, step); the total time.
double drive(ThreadTuner& tuner, long steps, const std::function<double(int, long)>& step_time) {
  double total = 0;
  for (long s = 0; s < steps; ++s) {
    const double t = step_time(tuner.threads(), s);
    total += t;
    tuner.record(t);
  }
  return total;
}

}  // namespace

TEST_CASE("thread tuner: within 10 % of the better fixed thread count, from 80x slower to 2x faster") {
  const long steps = 40000;  // a paper-size realization
  for (const double multi : {0.5, 0.8, 0.95, 1.05, 1.5, 4.0, 16.0, 80.0}) {  // time of a 2-thread step / 1-thread step
    CAPTURE(multi);
    ThreadTuner tuner(2);
    const double total = drive(tuner, steps, [&](int t, long) { return t == 1 ? 1.0 : multi; });
    const double best = steps * std::min(1.0, multi);
    CHECK(total <= 1.10 * best);
    CHECK(tuner.decisions() > 0);
    if (multi < 0.9) CHECK(tuner.multi_share() > 0.9);
    if (multi > 1.1) CHECK(tuner.multi_share() < 0.01);
  }
}

TEST_CASE("thread tuner: follows a competing job that starts and one that ends") {
  // 2 threads twice as fast until step 20,000, then 8x slower (another job took a core).
  ThreadTuner starts(2);
  const double a = drive(starts, 60000, [](int t, long s) { return t == 1 ? 1.0 : (s < 20000 ? 0.5 : 8.0); });
  CHECK(a <= 1.10 * (20000 * 0.5 + 40000 * 1.0));
  // The reverse: loaded at first, then free. Probes come less often after losses (the gap
  // doubles up to 128,000 steps), so the tuner is allowed to notice late; it must notice.
  ThreadTuner ends(2);
  long multi_late = 0;
  for (long s = 0; s < 400000; ++s) {
    const int t = ends.threads();
    ends.record(t == 1 ? 1.0 : (s < 20000 ? 8.0 : 0.5));
    if (s >= 300000 && t == 2) ++multi_late;
  }
  CHECK(multi_late > 90000);  // of the last 100,000 steps
}

TEST_CASE("thread tuner: the slow first steps of a T-thread probe (waking the pool) do not decide it") {
  // Each T-thread phase starts with two steps 4x slower (threads asleep); after them T is 2x faster.
  ThreadTuner tuner(2);
  int previous = 1, since_switch = 0;
  double total = 0;
  for (long s = 0; s < 40000; ++s) {
    const int t = tuner.threads();
    since_switch = t == previous ? since_switch + 1 : 0;
    previous = t;
    const double time = t == 1 ? 1.0 : (since_switch < 2 ? 4.0 : 0.5);
    total += time;
    tuner.record(time);
  }
  CHECK(tuner.multi_share() > 0.9);
  CHECK(total <= 1.10 * 40000 * 0.5 + 1000);
}

TEST_CASE("thread tuner: one thread is never tuned") {
  ThreadTuner one(1);
  for (int s = 0; s < 1000; ++s) {
    CHECK(one.threads() == 1);
    one.record(1.0);
  }
  CHECK(one.decisions() == 0);
}

namespace {

/// Made-up CPU times of a 2-CPU machine: `idle` idle CPUs on average, 100 ticks per second of
/// the simulated clock `now`.
struct FakeCpus {
  double now = 0, idle = 1.0;
  rdea::dem::IdleProbe probe() {
    return [this]() -> std::optional<CpuTimes> { return CpuTimes{100 * idle * now, 200 * now, 2}; };
  }
};

double drive_clocked(ThreadTuner& tuner, FakeCpus& cpus, long steps, const std::function<double(int, long)>& step_time) {
  double total = 0;
  for (long s = 0; s < steps; ++s) {
    const double t = step_time(tuner.threads(), s);
    total += t;
    cpus.now += t;
    tuner.record(t);
  }
  return total;
}

}  // namespace

TEST_CASE("thread tuner: with the CPUs busy with other work, no T-thread probe is run at all") {
  // Under load a T-thread step can take a whole time slice; the idle check skips those probes.
  FakeCpus cpus;
  cpus.idle = 0.05;
  ThreadTuner tuner(2, cpus.probe());
  const long steps = 200000;
  const double total = drive_clocked(tuner, cpus, steps, [](int t, long) { return t == 1 ? 1e-3 : 80e-3; });
  CHECK(tuner.multi_share() == 0.0);
  CHECK(tuner.skipped_probes() > 0);
  CHECK(total == doctest::Approx(steps * 1e-3).epsilon(1e-9));
}

TEST_CASE("thread tuner: idle CPUs let it probe and keep T threads when they are faster") {
  FakeCpus cpus;
  ThreadTuner tuner(2, cpus.probe());
  const long steps = 40000;
  const double total = drive_clocked(tuner, cpus, steps, [](int t, long) { return t == 1 ? 1e-3 : 0.5e-3; });
  CHECK(tuner.skipped_probes() == 0);
  CHECK(tuner.multi_share() > 0.9);
  CHECK(total <= 1.10 * steps * 0.5e-3);
}

TEST_CASE("thread tuner: a single-thread window shorter than the CPU ticks is extended until they tell") {
  // 20 microsecond steps: 100 of them are 2 ms, a fifth of a 10 ms tick. The window grows (100,
  // 200, 400, ... steps) until it spans kIdleTicks ticks per CPU, then the busy CPUs are seen.
  FakeCpus cpus;
  cpus.idle = 0.0;
  ThreadTuner tuner(2, cpus.probe());
  long single = 0;
  while (tuner.decisions() == 0) {
    REQUIRE(tuner.threads() == 1);
    cpus.now += 20e-6;
    tuner.record(20e-6);
    ++single;
  }
  CHECK(tuner.skipped_probes() == 1);
  CHECK(static_cast<double>(single) * 20e-6 * 100 >= ThreadTuner::kIdleTicks);  // ticks per CPU in the window
  CHECK(single <= ThreadTuner::kMaxProbeSteps);
}

TEST_CASE("thread tuner: this machine's CPU times are read for the CPUs the process may use") {
#if defined(__linux__)
  const auto a = rdea::dem::allowed_cpu_times();
  REQUIRE(a.has_value());
  CHECK(a->cpus >= 1);
  CHECK(a->idle >= 0.0);
  CHECK(a->idle <= a->total);
  // Busy for a while: the total grows, and by at least the ticks this thread was running (≥ 1).
  volatile double x = 0;
  std::optional<CpuTimes> b;
  for (int round = 0; round < 1000; ++round) {
    for (int k = 0; k < 1000000; ++k) x = x + 1e-9 * k;
    b = rdea::dem::allowed_cpu_times();
    REQUIRE(b.has_value());
    if (b->total - a->total >= 2 * a->cpus) break;
  }
  CHECK(b->cpus == a->cpus);
  CHECK(b->total - a->total >= 2 * a->cpus);
  CHECK(b->idle - a->idle <= b->total - a->total);
#else
  CHECK_FALSE(rdea::dem::allowed_cpu_times().has_value());
#endif
}
