#pragma once

#include "uq/core/registry.hpp"

namespace rdea::samplers {

/// Registers every sampler of this folder.
void register_components(uq::Registry& registry);

}  // namespace rdea::samplers
