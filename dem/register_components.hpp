#pragma once

#include "uq/core/registry.hpp"

namespace rdea::dem {

/// Registers the DEM models (dem.ucs).
void register_components(uq::Registry& registry);

}  // namespace rdea::dem
