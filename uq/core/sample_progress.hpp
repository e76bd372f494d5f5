#pragma once
/// What a long-running sample says about itself while it runs (e.g. a DEM realization: strain,
/// stress, broken bonds, steps/s), for the progress line: a realization at paper size runs for
/// minutes between finished samples. The model writes, the runner's progress display reads; both
/// from their own threads. The board also carries the runner's halt flag back to the model: a
/// second Ctrl-C (or --max-wall) stops the sample in flight, which the model says by throwing
/// SampleHalted; the sample is then left pending (not a failure, not a result) for --resume.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <mutex>
#include <string>
#include <utility>

namespace rdea::uq {

/// Thrown by a model that stopped its sample because SampleProgress::halt_flag() was set. Not a
/// std::exception, so no model's own catch of std::exception turns it into a failed sample;
/// Model::evaluate rethrows it and the runner leaves the sample pending.
struct SampleHalted {};

class SampleProgress {
 public:
  /// The flag the runner sets to stop the sample in flight (null: nobody stops it). A long loop
  /// reads it once (a pointer) and then loads it relaxed once per step: halted within a step.
  [[nodiscard]] const std::atomic<bool>* halt_flag() const { return halt_; }
  void set_halt_flag(const std::atomic<bool>* halt) { halt_ = halt; }
  /// The most steps a stepping model may take before it stops with SampleHalted (`rdea run
  /// --estimate` times a DEM realization over a few thousand steps instead of running it to its
  /// end); none by default. Read once before the loop, so it costs the loop nothing.
  [[nodiscard]] std::uint64_t step_cap() const { return step_cap_; }
  void set_step_cap(std::uint64_t steps) { step_cap_ = steps; }

  /// From the model, as often as it likes (it should throttle itself: a lock per call).
  void report(std::string text) {
    std::lock_guard guard(mutex_);
    text_ = std::move(text);
  }
  /// The runner, when a sample starts on this slot.
  void start(std::size_t sample) {
    std::lock_guard guard(mutex_);
    sample_ = sample;
    text_.clear();
  }
  /// "sample K: TEXT", or empty while the sample has said nothing.
  [[nodiscard]] std::string line() const {
    std::lock_guard guard(mutex_);
    return text_.empty() ? std::string{} : "sample " + std::to_string(sample_) + ": " + text_;
  }

 private:
  mutable std::mutex mutex_;
  const std::atomic<bool>* halt_ = nullptr;
  std::uint64_t step_cap_ = std::numeric_limits<std::uint64_t>::max();
  std::size_t sample_ = 0;
  std::string text_;
};

}  // namespace rdea::uq
