#pragma once
/// Declared parameters: each component states its parameters once (key, type, unit, bounds,
/// default, doc). Validation, default filling, `rdea describe` and docs/study-reference.md all
/// come from that one declaration.

#include <functional>
#include <optional>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "uq/core/diagnostics.hpp"

namespace rdea::uq {

enum class ParamType {
  number,       ///< finite double
  integer,      ///< whole number (JSON 10 or 10.0)
  boolean,
  string,       ///< optionally one of `choices`
  number_list,  ///< array of finite doubles
  string_list,  ///< array of strings
  number_map,   ///< object: name → finite double
  number_matrix,  ///< array of equally long arrays of finite doubles
  object,       ///< nested object, checked by the component that reads it
  object_list,  ///< array of objects, each checked by the component that reads it
};

/// "number", "integer", ... as written in messages and docs.
std::string type_name(ParamType type);

/// What a study knows while its sections are checked, for checks that look across sections
/// (e.g. a model naming an uncertain parameter that must exist in /parameters).
struct ResolveContext {
  std::vector<std::string> parameter_names;  ///< keys of the study's /parameters
  std::vector<std::string> field_names;      ///< keys of the study's /fields
  nlohmann::json sampler;                    ///< the resolved /sampler (for statistics tied to a design)
  std::uint64_t seed = 0;                    ///< the study seed (a design a statistic rebuilds: morris)
  std::string output_dir;                    ///< the resolved /output/dir when components are built (empty before)
  nlohmann::json parameters;                 ///< the resolved /parameters when components are built (metamodels)
};

/// One declared parameter. Built fluently: `decl.add("a", ParamType::number).with_unit("Pa")...`.
/// A number states its unit; an integer (a count) is in unit "1" and anything else has none, as
/// `add` sets them.
struct ParamSpec {
  std::string key;
  ParamType type = ParamType::number;
  std::string unit;  ///< SI unit; "1" for dimensionless numbers and every count (integer, set by add), "" where a unit makes no sense (strings, flags, objects)
  std::string doc;   ///< one line
  std::optional<nlohmann::json> default_value;  ///< none: the key is required
  bool nullable = false;  ///< may be null (an optional value with no default)
  std::optional<double> min, max;  ///< bounds on a number/integer or each list element
  bool min_open = false, max_open = false;
  std::optional<std::size_t> min_items;  ///< for lists and maps
  std::vector<std::string> choices;      ///< allowed strings

  ParamSpec& with_unit(std::string u) { unit = std::move(u); return *this; }
  ParamSpec& with_doc(std::string d) { doc = std::move(d); return *this; }
  ParamSpec& with_default(nlohmann::json v) { default_value = std::move(v); return *this; }
  /// Optional with no default: absent becomes null in the resolved study.
  ParamSpec& optional() { nullable = true; default_value = nullptr; return *this; }
  ParamSpec& at_least(double v) { min = v; min_open = false; return *this; }
  ParamSpec& above(double v) { min = v; min_open = true; return *this; }
  ParamSpec& at_most(double v) { max = v; max_open = false; return *this; }
  ParamSpec& below(double v) { max = v; max_open = true; return *this; }
  ParamSpec& with_min_items(std::size_t n) { min_items = n; return *this; }
  ParamSpec& one_of(std::vector<std::string> c) { choices = std::move(c); return *this; }

  /// The allowed range or choices in words, e.g. "(0, 1]", "≥ 1", "one of: a, b"; "" if free.
  [[nodiscard]] std::string allowed() const;
};

/// A cross-field check, run once every declared key of the object has passed its own checks.
using CrossCheck =
    std::function<void(const nlohmann::json& resolved, const std::string& path,
                       const ResolveContext& context, Diagnostics& diagnostics)>;

class ParamDecl {
 public:
  ParamSpec& add(std::string key, ParamType type);
  ParamDecl& check(CrossCheck check);

  /// Checks `input` (an object at JSON pointer `path`) against the declaration and returns it with
  /// defaults filled in. Every problem goes to `diagnostics`; keys in `reserved` (e.g. "type",
  /// read by whoever chose this component) are passed through untouched.
  nlohmann::json resolve(const nlohmann::json& input, const std::string& path,
                         const ResolveContext& context, Diagnostics& diagnostics,
                         const std::vector<std::string>& reserved = {"type"}) const;

  [[nodiscard]] const std::vector<ParamSpec>& specs() const { return specs_; }
  [[nodiscard]] std::vector<std::string> keys() const;

 private:
  std::vector<ParamSpec> specs_;
  std::vector<CrossCheck> checks_;
};

/// Checks one value against a spec; true if it passed (issues go to `diagnostics`).
bool check_value(const ParamSpec& spec, const nlohmann::json& value, const std::string& path,
                 Diagnostics& diagnostics);

/// Reports unknown keys of `object` (not in `accepted`) with a "did you mean" and the list.
void reject_unknown_keys(const nlohmann::json& object, const std::string& path,
                         const std::vector<std::string>& accepted, Diagnostics& diagnostics);

}  // namespace rdea::uq
