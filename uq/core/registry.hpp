#pragma once
/// Name → factory + declared parameters, for every kind of component a study can name.
/// Each folder has one explicit register_components(Registry&) (static self-registration would
/// silently lose entries when linked from a static library); unknown names fail loudly.

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "uq/core/distribution.hpp"
#include "uq/core/field.hpp"
#include "uq/core/model.hpp"
#include "uq/core/params.hpp"
#include "uq/core/sampler.hpp"
#include "uq/core/statistic.hpp"

namespace rdea::uq {

enum class Kind { model, sampler, statistic, distribution, field_generator, kernel };

/// "model", "sampler", ... as in messages and docs.
std::string kind_name(Kind kind);

/// What describes a component: from this come validation, `rdea describe` and the docs.
struct ComponentInfo {
  ComponentInfo() = default;
  /// A component's identity; its params and outputs are declared after.
  ComponentInfo(Kind k, std::string n, std::string s) : kind(k), name(std::move(n)), summary(std::move(s)) {}

  Kind kind = Kind::model;
  std::string name;      ///< e.g. "analytic.linear"
  std::string summary;   ///< one line
  ParamDecl params;
  std::vector<OutputSpec> outputs;  ///< models only: what evaluate() returns
};

class Registry;
class StudyDriver;

/// What a factory receives: its resolved parameters (defaults filled in) and the study around it.
struct BuildContext {
  const nlohmann::json& params;
  const std::string& path;         ///< JSON pointer of the component's object, for messages
  const ResolveContext& study;
  const Registry& registry;
};

template <class Base>
using Factory = std::function<std::unique_ptr<Base>(const BuildContext&)>;

template <class Base>
struct Entry {
  ComponentInfo info;
  Factory<Base> make;
};

class Registry {
 public:
  void add_model(ComponentInfo info, Factory<Model> make);
  /// The one line that registers a model class M: its static info() and a factory of M(context).
  template <class M>
  void add_model() {
    add_model(M::info(), [](const BuildContext& c) -> std::unique_ptr<Model> { return std::make_unique<M>(c); });
  }
  void add_sampler(ComponentInfo info, Factory<Sampler> make);
  void add_statistic(ComponentInfo info, Factory<Statistic> make);
  void add_distribution(ComponentInfo info, Factory<Distribution> make);
  void add_field_generator(ComponentInfo info, Factory<FieldGenerator> make);
  void add_kernel(ComponentInfo info, Factory<CorrelationKernel> make);
  /// A study kind's driver (uq/core/driver.hpp). Drivers resolve their sections in the order they are
  /// added, and a study is run by the last one added that claims it: each kind runs studies of
  /// the kinds before it (sweep points may converge, calibrations evaluate plain studies).
  void add_driver(std::shared_ptr<const StudyDriver> driver);
  [[nodiscard]] const std::vector<std::shared_ptr<const StudyDriver>>& drivers() const { return drivers_; }
  /// The driver that runs a resolved study (the plain driver claims every study).
  [[nodiscard]] const StudyDriver& driver_for(const nlohmann::json& resolved) const;

  /// The entry named `name` of kind `kind`, or nullptr.
  [[nodiscard]] const ComponentInfo* find(Kind kind, const std::string& name) const;
  /// Every component of every kind, sorted by kind then name.
  [[nodiscard]] std::vector<const ComponentInfo*> all() const;
  [[nodiscard]] std::vector<std::string> names(Kind kind) const;

  /// Resolves `input` (an object with "type") as a component of `kind` at `path`: checks the type
  /// name and every parameter; returns the object with defaults filled in. Issues go to `diagnostics`.
  nlohmann::json resolve(Kind kind, const nlohmann::json& input, const std::string& path,
                         const ResolveContext& context, Diagnostics& diagnostics) const;

  /// Builds a component from an object that resolve() accepted.
  std::unique_ptr<Model> make_model(const nlohmann::json& resolved, const std::string& path,
                                    const ResolveContext& context) const;
  std::unique_ptr<Sampler> make_sampler(const nlohmann::json& resolved, const std::string& path,
                                        const ResolveContext& context) const;
  std::unique_ptr<Statistic> make_statistic(const nlohmann::json& resolved, const std::string& path,
                                            const ResolveContext& context) const;
  std::unique_ptr<Distribution> make_distribution(const nlohmann::json& resolved,
                                                  const std::string& path,
                                                  const ResolveContext& context) const;
  std::unique_ptr<FieldGenerator> make_field_generator(const nlohmann::json& resolved,
                                                       const std::string& path,
                                                       const ResolveContext& context) const;
  std::unique_ptr<CorrelationKernel> make_kernel(const nlohmann::json& resolved, const std::string& path,
                                                 const ResolveContext& context) const;

 private:
  template <class Base>
  using Table = std::map<std::string, Entry<Base>>;

  void check_new(Kind kind, const ComponentInfo& info) const;
  template <class Base>
  std::unique_ptr<Base> make(const Table<Base>& table, const nlohmann::json& resolved,
                             const std::string& path, const ResolveContext& context) const;

  Table<Model> models_;
  Table<Sampler> samplers_;
  Table<Statistic> statistics_;
  Table<Distribution> distributions_;
  Table<FieldGenerator> field_generators_;
  Table<CorrelationKernel> kernels_;
  std::vector<std::shared_ptr<const StudyDriver>> drivers_;
};

/// Registers the components of uq itself: distributions and the base statistics.
void register_components(Registry& registry);

}  // namespace rdea::uq
