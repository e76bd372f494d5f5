#pragma once
/// What the field benches share: the registry, a component's JSON with its defaults, and points
/// in the paper's sample volume.

#include <vector>

#include <nlohmann/json.hpp>

#include "apps/components.hpp"
#include "uq/core/diagnostics.hpp"
#include "uq/core/field.hpp"
#include "uq/core/stream.hpp"

namespace rdea::bench {

inline const uq::Registry& registry() {
  static const uq::Registry r = app::make_registry();
  return r;
}

/// `spec` with its defaults filled in; throws InputError if it is not a valid `kind`.
inline nlohmann::json resolve(uq::Kind kind, const nlohmann::json& spec) {
  uq::Diagnostics d;
  nlohmann::json resolved = registry().resolve(kind, spec, "/bench", {}, d);
  d.throw_if_any();
  return resolved;
}

/// n points uniform at random in a 58 × 58 × 117 mm box (the volume of the paper's 31,400-particle
/// sample at porosity 0.48), always the same ones.
inline std::vector<uq::Point3> paper_box_points(std::size_t n) {
  uq::Stream s(77, 0, uq::StreamPurpose::model);
  std::vector<uq::Point3> p(n);
  for (auto& x : p) x = {0.058 * s.uniform(), 0.058 * s.uniform(), 0.117 * s.uniform()};
  return p;
}

}  // namespace rdea::bench
