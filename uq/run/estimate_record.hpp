#pragma once
/// What `rdea run --estimate` predicts for a study (uq/run/estimate.hpp), as kept in DIR/estimate.json,
/// and its comparison with a run: the part of the estimate the runner needs.

#include <cstddef>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "uq/run/parallelism.hpp"

namespace rdea::uq {

struct StudyEstimate {
  std::string name;
  std::size_t samples = 0;
  Parallelism parallel;
  std::size_t probed = 0;           ///< samples probed (run at once)
  double seconds_per_sample = 0.0;  ///< mean predicted wall time of one sample at that concurrency [s]
  double record_mb = 0.0;           ///< outputs kept per finished sample [MiB]
  double largest_series_mb = 0.0;   ///< a sample's longest output curve [MiB]
  double probe_rss_mb = 0.0;  ///< peak memory of this process during the probe [MiB]
  double probe_s = 0.0;       ///< wall time the probe took [s]
  std::string method;               ///< the model's cost-probe method
  nlohmann::json detail = nlohmann::json::object();  ///< the first probed sample's CostSample::detail

  /// ceil(samples / samples_at_once) rounds of one sample each.
  [[nodiscard]] double wall_s() const;
  /// Scenes in flight (the probe's peak) plus every sample's kept outputs plus, at a
  /// checkpoint, one curve matrix over all samples (results.h5 is assembled one curve at a time).
  [[nodiscard]] double memory_mb() const { return memory_mb_for(samples); }
  /// The same when `evaluated` samples are finished.
  [[nodiscard]] double memory_mb_for(std::size_t evaluated) const;
  /// What a run that evaluates `evaluated` samples should take [s].
  [[nodiscard]] double wall_s_for(std::size_t evaluated) const;
  [[nodiscard]] nlohmann::json to_json() const;
  static StudyEstimate from_json(const nlohmann::json& j);
};

/// The file a study's estimate is kept in.
std::filesystem::path estimate_path(const std::filesystem::path& dir);

/// Compares a run with the estimate kept in its directory, if any: {"predicted_wall_s",
/// "actual_wall_s", "ratio", "predicted_memory_mb", "peak_rss_mb"}; null without an estimate.
nlohmann::json compare_with_estimate(const std::filesystem::path& dir, std::size_t evaluated, double wall_s,
                                     double peak_rss_mb);

/// "1 h 02 min", "3 min 05 s", "12.3 s".
std::string format_duration(double seconds);

}  // namespace rdea::uq
