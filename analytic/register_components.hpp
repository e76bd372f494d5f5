#pragma once

#include "uq/core/registry.hpp"

namespace rdea::analytic {

/// Registers the analytic models (closed-form answers for testing the UQ machinery).
void register_components(uq::Registry& registry);

}  // namespace rdea::analytic
