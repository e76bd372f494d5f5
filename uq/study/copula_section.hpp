#pragma once
/// The study's /copulas section: dependence blocks among the uncertain scalar parameters
/// (uq/core/copula.hpp), checked when the study is resolved and built into Copula objects.

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "uq/core/params.hpp"

namespace rdea::uq {

class Copula;

/// A square correlation matrix's unit diagonal and symmetry (to 1e-12), the first fault reported at
/// its entry; true if it has neither (/copulas and /field_correlations check their matrices so).
bool check_correlation_entries(const nlohmann::json& matrix, const std::string& path, Diagnostics& diagnostics);

/// One block: {"type": gaussian|clayton|gumbel|frank, "parameters": [...], ...}.
const ParamDecl& copula_decl();

/// Checks /copulas of a resolved study (names, one block per parameter, each block's matrix or θ,
/// and the samplers and statistics that assume independent parameters) and fills defaults.
void resolve_copulas(nlohmann::json& resolved, const ResolveContext& context, Diagnostics& diagnostics);

/// The blocks of a resolved /copulas; `parameter_names` in the study's order.
std::vector<std::shared_ptr<const Copula>> build_copulas(const nlohmann::json& copulas,
                                                         const std::vector<std::string>& parameter_names);

/// "tau(a, b) = 0.5, ..." for `rdea validate`: the rank correlation each block implies.
std::string describe_copulas(const std::vector<std::shared_ptr<const Copula>>& copulas,
                             const std::vector<std::string>& parameter_names);

}  // namespace rdea::uq
