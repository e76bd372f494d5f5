#include "uq/run/estimate_record.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

namespace rdea::uq {

namespace fs = std::filesystem;
using nlohmann::json;

double StudyEstimate::wall_s() const { return wall_s_for(samples); }

double StudyEstimate::wall_s_for(std::size_t evaluated) const {
  const auto at_once = std::max<std::size_t>(1, parallel.samples_at_once);
  const auto rounds = static_cast<double>((evaluated + at_once - 1) / at_once);
  return rounds * seconds_per_sample;
}

double StudyEstimate::memory_mb_for(std::size_t evaluated) const {
  // Records of the finished samples, and one curve while results.h5 is written row by row.
  return probe_rss_mb + static_cast<double>(evaluated) * record_mb + largest_series_mb;
}

json StudyEstimate::to_json() const {
  return {{"study", name},
          {"samples", samples},
          {"cores", parallel.cores},
          {"samples_at_once", parallel.samples_at_once},
          {"parallelism", parallel.describe(samples)},
          {"probe_samples", probed},
          {"probe_s", probe_s},
          {"method", method},
          {"detail", detail},
          {"seconds_per_sample", seconds_per_sample},
          {"record_mb", record_mb},
          {"largest_series_mb", largest_series_mb},
          {"probe_rss_mb", probe_rss_mb},
          {"predicted_wall_s", wall_s()},
          {"predicted_memory_mb", memory_mb()}};
}

namespace {
/// j[key], or j[old] in an estimate.json written before the cost probe was named so.
const json& key_or_old(const json& j, const char* key, const char* old) { return j.contains(key) ? j.at(key) : j.at(old); }
}  // namespace

StudyEstimate StudyEstimate::from_json(const json& j) {
  StudyEstimate e;
  e.name = j.at("study").get<std::string>();
  e.samples = j.at("samples").get<std::size_t>();
  e.parallel.cores = j.at("cores").get<unsigned>();
  e.parallel.samples_at_once = j.at("samples_at_once").get<std::size_t>();
  e.probed = key_or_old(j, "probe_samples", "calibration_samples").get<std::size_t>();
  e.probe_s = key_or_old(j, "probe_s", "calibration_s").get<double>();
  e.method = j.at("method").get<std::string>();
  e.seconds_per_sample = j.at("seconds_per_sample").get<double>();
  e.record_mb = j.at("record_mb").get<double>();
  e.largest_series_mb = j.value("largest_series_mb", 0.0);
  e.probe_rss_mb = key_or_old(j, "probe_rss_mb", "calibration_rss_mb").get<double>();
  return e;
}

fs::path estimate_path(const fs::path& dir) { return dir / "estimate.json"; }

json compare_with_estimate(const fs::path& dir, std::size_t evaluated, double wall_s, double peak_rss) {
  std::ifstream in(estimate_path(dir));
  if (!in) return nullptr;
  StudyEstimate e;
  try {
    e = StudyEstimate::from_json(json::parse(in));
  } catch (const std::exception&) {
    return nullptr;  // an unreadable estimate is no reason to fail a finished run
  }
  const double predicted = e.wall_s_for(evaluated);
  return {{"predicted_wall_s", predicted},
          {"actual_wall_s", wall_s},
          {"ratio", predicted > 0 ? wall_s / predicted : 0.0},
          {"samples_evaluated", evaluated},
          {"predicted_memory_mb", e.memory_mb_for(evaluated)},
          {"peak_rss_mb", peak_rss}};
}

std::string format_duration(double seconds) {
  char buffer[64];
  if (std::lround(seconds / 60) >= 60) {
    const long minutes = std::lround(seconds / 60);
    std::snprintf(buffer, sizeof buffer, "%ld h %02ld min", minutes / 60, minutes % 60);
  } else if (std::lround(seconds) >= 60) {
    const long whole = std::lround(seconds);
    std::snprintf(buffer, sizeof buffer, "%ld min %02ld s", whole / 60, whole % 60);
  } else {
    std::snprintf(buffer, sizeof buffer, "%.1f s", seconds);
  }
  return buffer;
}

}  // namespace rdea::uq
