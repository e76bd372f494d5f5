#include "uq/core/display_units.hpp"

#include <array>
#include <cmath>
#include <utility>

namespace rdea::uq {

DisplayUnit display_unit(const std::string& unit, double magnitude) {
  if (!(magnitude > 0.0) || !std::isfinite(magnitude)) return {unit, 1.0};
  // Prefixes from the largest down; the first whose scale the magnitude reaches.
  using Prefixes = std::array<std::pair<const char*, double>, 4>;
  static const Prefixes up{{{"G", 1e9}, {"M", 1e6}, {"k", 1e3}, {"", 1.0}}};
  static const Prefixes down{{{"", 1.0}, {"m", 1e-3}, {"µ", 1e-6}, {"n", 1e-9}}};
  const Prefixes* prefixes = nullptr;
  if (unit == "Pa" || unit == "N") prefixes = &up;
  if (unit == "m" || unit == "s") prefixes = &down;
  if (prefixes == nullptr) return {unit, 1.0};
  for (const auto& [prefix, scale] : *prefixes) {
    if (magnitude >= scale) return {prefix + unit, scale};
  }
  return {prefixes->back().first + unit, prefixes->back().second};
}

}  // namespace rdea::uq
