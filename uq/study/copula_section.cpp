#include "uq/study/copula_section.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

#include "uq/core/copula.hpp"
#include "uq/core/diagnostics.hpp"

namespace rdea::uq {

using nlohmann::json;

namespace {

/// Samplers and statistics whose meaning rests on independent parameters.
const std::vector<std::string> kIndependentSamplers = {"saltelli", "morris", "design"};
const std::vector<std::string> kIndependentStatistics = {"sobol_indices", "morris", "pce", "kriging", "rbd_fast"};

bool contains(const std::vector<std::string>& list, const std::string& name) {
  return std::find(list.begin(), list.end(), name) != list.end();
}

ParamDecl make_copula_decl() {
  ParamDecl d;
  d.add("type", ParamType::string).one_of({"gaussian", "clayton", "gumbel", "frank"}).with_doc(
      "The copula: 'gaussian' (any number of parameters, a correlation matrix), or one of the bivariate "
      "Archimedean families 'clayton' (lower-tail dependence), 'gumbel' (upper-tail) and 'frank' (none).");
  d.add("parameters", ParamType::string_list).with_min_items(2).with_doc(
      "Names of the dependent parameters (keys of /parameters), each in one block at most; exactly two for an "
      "Archimedean copula, the first conditioning the second.");
  d.add("matrix", ParamType::number_matrix).with_unit("1").at_least(-1).at_most(1).optional().with_doc(
      "gaussian: the correlation matrix in the order of 'parameters' (symmetric, unit diagonal, positive "
      "semidefinite), of the measure named by 'measure'.");
  d.add("measure", ParamType::string).one_of({"normal_scores", "kendall", "spearman"})
      .with_default("normal_scores").with_doc(
          "gaussian: what 'matrix' holds — the correlation of the normal scores Phi^-1(F(x)) (the copula's own "
          "parameter), or Kendall's tau (rho = sin(pi tau / 2)), or Spearman's rho (rho = 2 sin(pi rho_S / 6)).");
  d.add("theta", ParamType::number).with_unit("1").optional().with_doc(
      "Archimedean: the family's parameter — clayton > 0, gumbel >= 1 (1: independent), frank != 0 (< 0: "
      "negative dependence); or give kendall_tau instead.");
  d.add("kendall_tau", ParamType::number).with_unit("1").above(-1).below(1).optional().with_doc(
      "Archimedean: Kendall's tau instead of theta — clayton (0, 1), gumbel [0, 1), frank (-1, 1) without 0.");
  return d;
}

void check_matrix(const json& block, const std::string& path, Diagnostics& diagnostics) {
  const std::size_t m = block["parameters"].size();
  const json& matrix = block["matrix"];
  const std::string mpath = pointer_append(path, "matrix");
  if (matrix.is_null()) {
    diagnostics.error(mpath, "a gaussian copula needs its correlation matrix (" + std::to_string(m) + " x " +
                                 std::to_string(m) + ")");
    return;
  }
  if (matrix.size() != m || matrix[0].size() != m) {
    diagnostics.error(mpath, "must be " + std::to_string(m) + " x " + std::to_string(m) + " (one row and column per parameter)");
    return;
  }
  if (!check_correlation_entries(matrix, mpath, diagnostics)) return;
  for (const char* key : {"theta", "kendall_tau"}) {
    if (!block[key].is_null()) diagnostics.error(pointer_append(path, key), "is for the Archimedean copulas; a gaussian one takes 'matrix'");
  }
}

void check_archimedean(const json& block, const std::string& path, Diagnostics& diagnostics) {
  const std::string type = block["type"].get<std::string>();
  if (block["parameters"].size() != 2) {
    diagnostics.error(pointer_append(path, "parameters"),
                      "a " + type + " copula joins exactly two parameters; got " +
                          std::to_string(block["parameters"].size()) + " (use a gaussian copula for more, or one " +
                          type + " block per pair of otherwise independent parameters)");
  }
  if (!block["matrix"].is_null()) diagnostics.error(pointer_append(path, "matrix"), "is for the gaussian copula; a " + type + " one takes theta or kendall_tau");
  const bool has_theta = !block["theta"].is_null(), has_tau = !block["kendall_tau"].is_null();
  if (has_theta == has_tau) {
    diagnostics.error(path, std::string(has_theta ? "gives both theta and kendall_tau" : "needs theta or kendall_tau") +
                                ": give one of them");
    return;
  }
  if (has_theta) {
    const double theta = block["theta"].get<double>();
    const std::string tpath = pointer_append(path, "theta");
    if (type == "clayton" && !(theta > 0.0)) diagnostics.error(tpath, "a clayton copula needs theta > 0; got " + describe_value(theta));
    if (type == "gumbel" && !(theta >= 1.0)) diagnostics.error(tpath, "a gumbel copula needs theta >= 1 (1: independent); got " + describe_value(theta));
    if (type == "frank" && theta == 0.0) diagnostics.error(tpath, "theta 0 is independence: remove the block");
    if (std::abs(theta) > 1e4) diagnostics.error(tpath, "|theta| above 1e4 is comonotone to rounding: use one parameter for both");
  } else {
    const double tau = block["kendall_tau"].get<double>();
    const std::string tpath = pointer_append(path, "kendall_tau");
    if (type == "clayton" && !(tau > 0.0)) diagnostics.error(tpath, "a clayton copula's tau lies in (0, 1); got " + describe_value(tau));
    if (type == "gumbel" && !(tau >= 0.0)) diagnostics.error(tpath, "a gumbel copula's tau lies in [0, 1); got " + describe_value(tau));
    if (type == "frank" && tau == 0.0) diagnostics.error(tpath, "tau 0 is independence: remove the block");
    if (std::abs(tau) > 0.9995) diagnostics.error(tpath, "|tau| above 0.9995 is comonotone to rounding: use one parameter for both");
  }
}

/// The matrix of normal-score correlations a resolved gaussian block stands for, row-major.
std::vector<double> normal_score_matrix(const json& block) {
  const std::string measure = block["measure"].get<std::string>();
  std::vector<double> r;
  for (const auto& row : block["matrix"]) {
    for (const auto& v : row) {
      const double x = v.get<double>();
      r.push_back(measure == "kendall" ? gaussian_rho_from_kendall(x)
                  : measure == "spearman" ? gaussian_rho_from_spearman(x)
                                          : x);
    }
  }
  return r;
}

void check_block(json& block, const std::string& path, const ResolveContext& context, std::set<std::string>& used,
                 Diagnostics& diagnostics) {
  const std::size_t before = diagnostics.size();
  for (std::size_t k = 0; k < block["parameters"].size(); ++k) {
    const std::string name = block["parameters"][k].get<std::string>();
    const std::string p = pointer_append(pointer_append(path, "parameters"), k);
    if (!contains(context.parameter_names, name)) {
      diagnostics.error(p, "no uncertain parameter named '" + name + "' in /parameters" +
                               did_you_mean(name, context.parameter_names) + "; defined: " + join(context.parameter_names));
    } else if (!used.insert(name).second) {
      diagnostics.error(p, "parameter '" + name + "' is already in a copula block (listed twice, or in two "
                           "blocks: merge them into one gaussian block)");
    }
  }
  if (block["type"] == "gaussian") {
    check_matrix(block, path, diagnostics);
    if (diagnostics.size() != before) return;
    // The factorisation's own refusal (not positive semidefinite), reported at the matrix.
    try {
      std::vector<std::size_t> members(block["parameters"].size());
      for (std::size_t k = 0; k < members.size(); ++k) members[k] = k;
      const GaussianCopula copula(members, normal_score_matrix(block));
    } catch (const std::invalid_argument& e) {
      const bool converted = block["measure"] != "normal_scores";
      diagnostics.error(pointer_append(path, "matrix"),
                        std::string(converted ? "converted to normal-score correlations, " : "") + e.what() +
                            " (check for inconsistent entries such as rho_12 = rho_13 = 0.9, rho_23 = -0.9)");
    }
  } else {
    check_archimedean(block, path, diagnostics);
  }
}

/// A copula with a sampler or statistic that assumes independent parameters is refused.
void check_independence_users(const json& resolved, Diagnostics& diagnostics) {
  if (resolved.contains("sampler") && resolved["sampler"].is_object() && resolved["sampler"].contains("type") &&
      resolved["sampler"]["type"].is_string()) {
    const std::string sampler = resolved["sampler"]["type"].get<std::string>();
    if (contains(kIndependentSamplers, sampler)) {
      diagnostics.error("/copulas", "sampler '" + sampler + "' " +
                                        (sampler == "design" ? "gives the parameters' values themselves, so a copula has nothing to act on"
                                                             : "builds its design for independent parameters (its indices would be wrong)") +
                                        ": use mc, lhs or sobol with /copulas, or remove /copulas");
    }
  }
  if (!resolved.contains("statistics") || !resolved["statistics"].is_array()) return;
  for (std::size_t i = 0; i < resolved["statistics"].size(); ++i) {
    const json& s = resolved["statistics"][i];
    if (!s.is_object() || !s.contains("type") || !s["type"].is_string()) continue;
    const std::string type = s["type"].get<std::string>();
    if (contains(kIndependentStatistics, type)) {
      diagnostics.error(pointer_append("/statistics", i),
                        "'" + type + "' assumes independent parameters (its indices or basis split the variance by "
                                     "parameter), and /copulas makes some dependent; remove one of them");
    }
  }
}

}  // namespace

bool check_correlation_entries(const json& matrix, const std::string& path, Diagnostics& diagnostics) {
  const std::size_t m = matrix.size();
  for (std::size_t i = 0; i < m; ++i) {
    if (matrix[i][i].get<double>() != 1.0) {
      diagnostics.error(pointer_append(pointer_append(path, i), i),
                        "diagonal entries of a correlation matrix must be 1; got " + describe_value(matrix[i][i]));
      return false;
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (std::abs(matrix[i][j].get<double>() - matrix[j][i].get<double>()) > 1e-12) {
        diagnostics.error(pointer_append(pointer_append(path, i), j),
                          "must equal entry [" + std::to_string(j) + "][" + std::to_string(i) +
                              "] (a correlation matrix is symmetric)");
        return false;
      }
    }
  }
  return true;
}

const ParamDecl& copula_decl() {
  static const ParamDecl d = make_copula_decl();
  return d;
}

void resolve_copulas(json& resolved, const ResolveContext& context, Diagnostics& diagnostics) {
  if (!resolved.contains("copulas") || !resolved["copulas"].is_array()) return;
  json& copulas = resolved["copulas"];
  std::set<std::string> used;
  for (std::size_t i = 0; i < copulas.size(); ++i) {
    const std::string path = pointer_append("/copulas", i);
    const std::size_t before = diagnostics.size();
    copulas[i] = copula_decl().resolve(copulas[i], path, context, diagnostics, {});
    if (diagnostics.size() != before) continue;
    check_block(copulas[i], path, context, used, diagnostics);
  }
  if (!copulas.empty()) check_independence_users(resolved, diagnostics);
}

std::vector<std::shared_ptr<const Copula>> build_copulas(const json& copulas,
                                                         const std::vector<std::string>& parameter_names) {
  std::vector<std::shared_ptr<const Copula>> out;
  for (const auto& block : copulas) {
    std::vector<std::size_t> members;
    for (const auto& name : block["parameters"]) {
      members.push_back(static_cast<std::size_t>(
          std::find(parameter_names.begin(), parameter_names.end(), name.get<std::string>()) - parameter_names.begin()));
    }
    const std::string type = block["type"].get<std::string>();
    if (type == "gaussian") {
      out.push_back(std::make_shared<GaussianCopula>(members, normal_score_matrix(block)));
    } else {
      const ArchimedeanFamily family = archimedean_family(type);
      const double theta = block["theta"].is_null() ? archimedean_theta(family, block["kendall_tau"].get<double>())
                                                    : block["theta"].get<double>();
      out.push_back(std::make_shared<ArchimedeanCopula>(family, members[0], members[1], theta));
    }
  }
  return out;
}

std::string describe_copulas(const std::vector<std::shared_ptr<const Copula>>& copulas,
                             const std::vector<std::string>& parameter_names) {
  std::ostringstream out;
  for (const auto& c : copulas) {
    const auto& m = c->members();
    for (std::size_t a = 0; a < m.size(); ++a) {
      for (std::size_t b = a + 1; b < m.size(); ++b) {
        if (out.tellp() > 0) out << ", ";
        out << "tau(" << parameter_names[m[a]] << ", " << parameter_names[m[b]] << ") = " << format_g(c->kendall_tau(a, b));
      }
    }
  }
  return out.str();
}

}  // namespace rdea::uq
