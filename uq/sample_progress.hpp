#pragma once
/// What a long-running sample says about itself while it runs (e.g. a DEM realization: strain,
/// stress, broken bonds, steps/s), for the progress line: a realization at paper size runs for
/// minutes between finished samples. The model writes, the runner's progress display reads; both
/// from their own threads.

#include <cstddef>
#include <mutex>
#include <string>
#include <utility>

namespace rdea::uq {

class SampleProgress {
 public:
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
  std::size_t sample_ = 0;
  std::string text_;
};

}  // namespace rdea::uq
