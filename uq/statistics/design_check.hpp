#pragma once
/// The check of a statistic tied to a sampling design (sobol_indices, morris): the study's
/// sampler must be the one that lays that design out.

#include <string>

#include "uq/core/diagnostics.hpp"
#include "uq/core/params.hpp"

namespace rdea::uq {

/// An error at `path`/type unless the study's sampler is `sampler`: "statistic 'NAME' needs the
/// 'SAMPLER' sampler (WHAT); got 'TYPE'".
void require_design_sampler(const ResolveContext& study, const std::string& path, const std::string& statistic,
                            const std::string& sampler, const std::string& what, Diagnostics& d);

}  // namespace rdea::uq
