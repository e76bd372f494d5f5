#pragma once
/// Chooses, while a scene steps, between its T OpenMP threads and one. Threads that share their
/// cores with other work can run far slower than one thread — each step has several parallel
/// loops, and a barrier waits for whichever thread the OS has set aside (measured: 2 threads 16×
/// slower than 1 under a competing load). A step's results are bitwise the same for any thread
/// count (docs/theory.md, "Determinism"), so the tuner may switch between steps: it times a short
/// window of single-threaded steps, then one of T threads (cut short as soon as T is clearly
/// losing), keeps the faster for a while and probes again — at once if T-thread steps grow slower
/// than a single thread was. Before a T-thread probe it asks how idle this process's CPUs were
/// during the single-thread window (an IdleProbe: cpu_idle.hpp reads /proc/stat): when other work
/// kept them busy, T threads cannot win and the probe — which under load costs whole time slices —
/// is skipped as a loss. Pure logic on measured step times and CPU times, so it is tested with
/// made-up ones (tests/verification/thread_tuner_test.cpp).

#include <algorithm>
#include <cstdint>
#include <functional>
#include <optional>

namespace rdea::dem {

/// Cumulative CPU time of the CPUs a process may run on (any unit, e.g. jiffies).
struct CpuTimes {
  double idle = 0;   ///< summed over those CPUs
  double total = 0;  ///< summed over those CPUs
  int cpus = 0;
};
/// The current CpuTimes, or nothing where they cannot be read.
using IdleProbe = std::function<std::optional<CpuTimes>()>;

class ThreadTuner {
 public:
  /// Steps per probe window, steps between probes after T won, and the cap of that gap after a
  /// run of losses (it doubles with each loss, so a loaded machine pays less and less for probing).
  static constexpr int kProbeSteps = 100;
  static constexpr std::int64_t kRunSteps = 4000, kMaxRunSteps = 128000;
  /// A T-thread probe is abandoned once its time exceeds this factor × the single-thread time for
  /// as many steps (beyond the warm-up budget): T cannot win from there.
  static constexpr double kGiveUp = 1.2;
  /// The first steps of a T-thread probe wake the pool's sleeping threads (or create them): they
  /// are not timed for the decision (counted, they made T lose every probe on a quiet machine at
  /// 2,000 particles), and may together cost up to kWarmBudget single-thread steps.
  static constexpr int kWarmup = 2;
  static constexpr double kWarmBudget = 10.0;
  /// While running on T threads, every kWatchSteps steps are compared with the single-thread time:
  /// above kWatchLimit × it (well above the spread of step times from neighbour rebuilds and
  /// bursts of breakage), probe again at once.
  static constexpr int kWatchSteps = 20;
  static constexpr double kWatchLimit = 1.5;

  /// Idle CPUs (summed idle share of this process's CPUs) below this share of the T − 1 extra
  /// threads over a single-thread window: they would wait for the cores other work holds.
  static constexpr double kIdleNeeded = 0.5;
  /// The single-thread window also lasts until its CPU times span this many ticks per CPU, so that
  /// the idle share is measured (kProbeSteps short steps of a small scene can be one tick).
  static constexpr double kIdleTicks = 4;
  static constexpr int kMaxProbeSteps = 5000;

  explicit ThreadTuner(int threads, IdleProbe idle = {}) : capacity_(std::max(1, threads)), idle_(std::move(idle)) {
    if (capacity_ > 1) start(Phase::probe_single);
  }

  /// Threads for the next step.
  [[nodiscard]] int threads() const { return capacity_ == 1 ? 1 : phase_ == Phase::probe_multi ? capacity_ : current_; }

  /// Reports that the last step, run with threads(), took `seconds`.
  void record(double seconds) {
    if (capacity_ == 1) return;
    if (current_ == capacity_ || phase_ == Phase::probe_multi) ++multi_steps_;
    ++steps_;
    switch (phase_) {
      case Phase::probe_single:
        sum_ += seconds;
        if (++count_ >= next_check_) {
          const std::optional<double> idle = idle_cpus();
          if (!idle && mark_ && count_ < kMaxProbeSteps) {  // too short to tell yet: look again later
            next_check_ *= 2;
            break;
          }
          single_ = sum_ / count_;
          if (idle && *idle < kIdleNeeded * (capacity_ - 1)) {
            ++skipped_;
            decide(false);
          } else {
            start(Phase::probe_multi);
          }
        }
        break;
      case Phase::probe_multi:
        // Give up as soon as the probe, warm-up included, has cost more than a warm-up budget
        // plus kGiveUp × the single-thread time of its timed steps: under load one T-thread step
        // can take a whole time slice (~80 steps' worth), so the probe must stop after one.
        total_ += seconds;
        if (total_ > single_ * (kWarmBudget + kGiveUp * count_)) {
          decide(false);
          break;
        }
        if (warm_ < kWarmup) {
          ++warm_;
          break;
        }
        sum_ += seconds;
        if (++count_ == kProbeSteps) decide(sum_ / kProbeSteps < single_);
        break;
      case Phase::run:
        if (--left_ <= 0) {
          start(Phase::probe_single);
        } else if (current_ == capacity_) {
          // Watch the T-thread steps: a job that starts now must not cost the whole gap.
          sum_ += seconds;
          if (++count_ == kWatchSteps) {
            if (sum_ / kWatchSteps > kWatchLimit * single_) {
              start(Phase::probe_single);
            } else {
              sum_ = 0;
              count_ = 0;
            }
          }
        }
        break;
    }
  }

  [[nodiscard]] int capacity() const { return capacity_; }
  /// Share of the steps so far run on all threads (a diagnostic).
  [[nodiscard]] double multi_share() const { return steps_ == 0 ? 0.0 : static_cast<double>(multi_steps_) / static_cast<double>(steps_); }
  [[nodiscard]] int decisions() const { return decisions_; }
  /// T-thread probes skipped because this process's CPUs were busy with other work.
  [[nodiscard]] int skipped_probes() const { return skipped_; }

 private:
  enum class Phase { probe_single, probe_multi, run };

  void start(Phase p) {
    phase_ = p;
    sum_ = 0;
    count_ = 0;
    warm_ = 0;
    total_ = 0;
    if (p == Phase::probe_single) {
      current_ = 1;
      next_check_ = kProbeSteps;
      mark_ = idle_ ? idle_() : std::nullopt;
    }
  }

  /// Idle CPUs over the single-thread window so far: the summed idle share of this process's
  /// CPUs (the one running this scene is busy, so at most cpus − 1); nothing when unknown or
  /// when the window spans fewer than kIdleTicks ticks per CPU.
  [[nodiscard]] std::optional<double> idle_cpus() const {
    if (!mark_) return std::nullopt;
    const std::optional<CpuTimes> now = idle_();
    if (!now || now->cpus != mark_->cpus || now->cpus <= 0) return std::nullopt;
    const double total = now->total - mark_->total;
    if (!(total >= kIdleTicks * now->cpus)) return std::nullopt;
    return now->cpus * std::clamp((now->idle - mark_->idle) / total, 0.0, 1.0);
  }

  void decide(bool multi_wins) {
    ++decisions_;
    current_ = multi_wins ? capacity_ : 1;
    gap_ = multi_wins ? kRunSteps : std::min(kMaxRunSteps, losses_ == 0 ? kRunSteps : 2 * gap_);
    losses_ = multi_wins ? 0 : losses_ + 1;
    left_ = gap_;
    phase_ = Phase::run;
    sum_ = 0;
    count_ = 0;
  }

  int capacity_;
  IdleProbe idle_;
  std::optional<CpuTimes> mark_;  ///< CPU times at the start of the single-thread window
  Phase phase_ = Phase::probe_single;
  int current_ = 1;      ///< threads in the run phase
  int count_ = 0;        ///< timed steps in the current probe
  int next_check_ = kProbeSteps;  ///< step count of the single-thread window's next look at the CPUs
  int warm_ = 0;         ///< untimed warm-up steps of a T-thread probe so far
  double total_ = 0;     ///< all its time, warm-up included [s]
  double sum_ = 0;       ///< their time [s]
  double single_ = 0;    ///< mean single-thread step of the last probe [s]
  std::int64_t left_ = 0, gap_ = kRunSteps;
  int losses_ = 0, decisions_ = 0, skipped_ = 0;
  std::int64_t steps_ = 0, multi_steps_ = 0;
};

}  // namespace rdea::dem
