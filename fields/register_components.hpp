#pragma once

#include "uq/core/registry.hpp"

namespace rdea::fields {

/// Registers the random-field generators of this folder.
void register_components(uq::Registry& registry);

}  // namespace rdea::fields
