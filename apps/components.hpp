#pragma once

#include "uq/core/registry.hpp"

namespace rdea::app {

/// The registry with every component of every folder: the one place that composes them.
uq::Registry make_registry();

}  // namespace rdea::app
