#pragma once
/// The scene options → the list of boundaries a Simulation walks (platens, then side walls, then
/// the factories of SceneOptions::boundaries).

#include <memory>
#include <vector>
#include "dem/boundary.hpp"
#include "dem/particles.hpp"
#include "dem/scene_options.hpp"

namespace rdea::dem {

/// The boundaries `options` asks for, built for the particles `p` in the order the step walks
/// them: the platens (PlatenOptions::enabled), the side walls, then SceneOptions::boundaries.
/// The one place that maps the built-in options to boundary types (boundary.cpp).
std::vector<std::unique_ptr<Boundary>> scene_boundaries(const Particles& p, const SceneOptions& options);

}  // namespace rdea::dem
