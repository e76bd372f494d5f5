#pragma once
/// Metamodels of a study's outputs over its scalar parameters, fitted to the study's own samples:
/// `pce` (polynomial chaos by least squares, uq/metamodels/polynomial_chaos.hpp) and `kriging`
/// (universal kriging, uq/metamodels/gaussian_process.hpp), each with its leave-one-out Q² and the
/// Sobol' indices it implies (docs/theory.md "Metamodels"). Random fields are not inputs: what
/// they add to an output is, to the metamodel, noise that lowers Q².

#include <memory>
#include <string>
#include <vector>

#include "uq/core/distribution.hpp"
#include "uq/core/registry.hpp"
#include "uq/core/statistic.hpp"
#include "uq/metamodels/polynomial_chaos.hpp"

namespace rdea::uq {

/// A parameter as a metamodel sees it: its distribution, and its PCE family (Legendre for a
/// uniform parameter, Hermite through Φ⁻¹(F(x)) for any other).
struct MetamodelInput {
  std::string name;
  std::shared_ptr<const Distribution> distribution;
  PolyFamily family = PolyFamily::hermite;
};

/// Every /parameters entry of the study, built through the registry (InputError at `path` for a
/// study without parameters).
std::vector<MetamodelInput> metamodel_inputs(const ResolveContext& context, const Registry& registry,
                                             const std::string& path);

class MetamodelStatistic : public Statistic {
 public:
  MetamodelStatistic(std::vector<std::string> outputs, std::vector<MetamodelInput> inputs)
      : outputs_(std::move(outputs)), inputs_(std::move(inputs)) {}
  [[nodiscard]] nlohmann::json compute(std::span<const double>) const override { return nlohmann::json::object(); }
  [[nodiscard]] bool per_output() const override { return false; }
  [[nodiscard]] std::vector<std::string> variables() const override;
  [[nodiscard]] nlohmann::json compute_variables(
      const std::vector<std::pair<std::string, std::vector<double>>>& columns) const override;

 protected:
  /// The metamodel of one output from u = F(x) (n × d, in (0, 1)) and y; its block.
  [[nodiscard]] virtual nlohmann::json fit(const Eigen::MatrixXd& u, const Eigen::VectorXd& y) const = 0;
  /// {"x1": v, ...} from one value per input.
  [[nodiscard]] nlohmann::json by_input(const std::vector<double>& v) const;
  /// {"x1,x2": v, ...} from the row-major upper triangle.
  [[nodiscard]] nlohmann::json by_pair(const std::vector<double>& v) const;
  std::vector<std::string> outputs_;
  std::vector<MetamodelInput> inputs_;
};

class PceStatistic final : public MetamodelStatistic {
 public:
  PceStatistic(std::vector<std::string> outputs, std::vector<MetamodelInput> inputs, int max_degree, double q,
               bool sparse)
      : MetamodelStatistic(std::move(outputs), std::move(inputs)), max_degree_(max_degree), q_(q), sparse_(sparse) {}
  static ComponentInfo info();
  [[nodiscard]] std::string relation_key() const override { return "pce"; }

 private:
  [[nodiscard]] nlohmann::json fit(const Eigen::MatrixXd& u, const Eigen::VectorXd& y) const override;
  int max_degree_;
  double q_;
  bool sparse_;
};

class KrigingStatistic final : public MetamodelStatistic {
 public:
  KrigingStatistic(std::vector<std::string> outputs, std::vector<MetamodelInput> inputs, std::size_t sobol_samples,
                   std::size_t restarts, std::uint64_t seed)
      : MetamodelStatistic(std::move(outputs), std::move(inputs)), sobol_samples_(sobol_samples), restarts_(restarts),
        seed_(seed) {}
  static ComponentInfo info();
  [[nodiscard]] std::string relation_key() const override { return "kriging"; }

 private:
  [[nodiscard]] nlohmann::json fit(const Eigen::MatrixXd& u, const Eigen::VectorXd& y) const override;
  std::size_t sobol_samples_, restarts_;
  std::uint64_t seed_;
};

}  // namespace rdea::uq
