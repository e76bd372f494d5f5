#include "uq/drivers/tables.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "uq/run/estimate.hpp"

namespace rdea::uq {

std::string format_number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.5g", v);
  return buffer;
}

std::string cell(const nlohmann::json& entry, const nlohmann::json::json_pointer& pointer, double scale) {
  if (!entry.contains(pointer) || !entry[pointer].is_number()) return "-";
  return format_number(entry[pointer].get<double>() / scale);
}

DisplayUnit row_unit(const nlohmann::json& entry) {
  double magnitude = 0.0;
  for (const char* key : {"mean", "min", "max"}) {
    if (entry.contains(key) && entry[key].is_number()) magnitude = std::max(magnitude, std::abs(entry[key].get<double>()));
  }
  return display_unit(entry.value("unit", std::string()), magnitude);
}

int name_width(const nlohmann::json& outputs) {
  int width = 16;
  for (const auto& item : outputs.items()) width = std::max(width, static_cast<int>(item.key().size()));
  return width;
}

void print_estimate_comparison(const nlohmann::json& summary) {
  if (!summary.contains("estimate")) return;
  const auto& e = summary["estimate"];
  std::printf("estimate (rdea run --estimate): predicted %s, took %s (actual/predicted %.2f); memory predicted %.0f MB, "
              "peak %.0f MB\n",
              format_duration(e["predicted_wall_s"].get<double>()).c_str(),
              format_duration(e["actual_wall_s"].get<double>()).c_str(), e["ratio"].get<double>(),
              e["predicted_memory_mb"].get<double>(), e["peak_rss_mb"].get<double>());
}

}  // namespace rdea::uq
