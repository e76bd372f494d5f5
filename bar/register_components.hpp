#pragma once

#include "uq/core/registry.hpp"

namespace rdea::bar {

/// Registers the bar models (`bar.dynamic`).
void register_components(uq::Registry& registry);

}  // namespace rdea::bar
