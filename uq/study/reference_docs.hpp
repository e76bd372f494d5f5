#pragma once
/// Human-readable descriptions generated from the declared parameters: `rdea describe` and
/// docs/study-reference.md, so the docs cannot drift from the code.

#include <string>

#include "uq/core/registry.hpp"

namespace rdea::uq {

/// Plain-text description of one component for the terminal.
std::string describe_component(const ComponentInfo& info);
/// Plain-text description of the study file's own sections (`rdea describe study`).
std::string describe_study_sections(const Registry& registry);
/// The whole study reference in Markdown (docs/study-reference.md).
std::string study_reference_markdown(const Registry& registry);

}  // namespace rdea::uq
