#include "uq/core/params.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

namespace rdea::uq {

namespace {

using nlohmann::json;

/// Shortest text that reads back as v: 1e9 prints as 1000000000, 0.1 as 0.1.
std::string format_number(double v) {
  char buffer[64];
  const bool whole = std::floor(v) == v && std::abs(v) < 1e15;
  const auto result = whole ? std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::fixed)
                            : std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, result.ptr);
}

bool is_finite_number(const json& v) {
  return v.is_number() && (!v.is_number_float() || std::isfinite(v.get<double>()));
}

bool is_whole_number(const json& v) {
  if (v.is_number_integer() || v.is_number_unsigned()) return true;
  if (!v.is_number_float()) return false;
  const double d = v.get<double>();
  return std::isfinite(d) && std::floor(d) == d && std::abs(d) < 9.0e15;
}

std::string json_kind(const json& v) {
  if (v.is_null()) return "null";
  if (v.is_boolean()) return "a boolean";
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "an array";
  return "an object";
}

/// NaN-safe: a NaN fails every comparison and so is out of range.
bool in_range(const ParamSpec& spec, double v) {
  if (spec.min && !(spec.min_open ? v > *spec.min : v >= *spec.min)) return false;
  if (spec.max && !(spec.max_open ? v < *spec.max : v <= *spec.max)) return false;
  return true;
}

bool check_number(const ParamSpec& spec, const json& v, const std::string& path, bool whole,
                  Diagnostics& diagnostics) {
  if (!v.is_number()) {
    diagnostics.error(path, "must be " + std::string(whole ? "an integer" : "a number") + "; got " +
                                json_kind(v) + " " + describe_value(v));
    return false;
  }
  if (!is_finite_number(v)) {
    diagnostics.error(path, "must be a finite number; got " + describe_value(v) +
                                " (NaN, infinity or a value beyond the range of a double)");
    return false;
  }
  if (whole && !is_whole_number(v)) {
    const double d = v.get<double>();
    if (std::floor(d) == d && !(d < 18446744073709551616.0)) {
      // Digits beyond 2^64 − 1 are read as a floating-point number: it is whole, just too large.
      diagnostics.error(path, "must be below 2^64 = 18446744073709551616; got " + describe_value(v));
    } else if (std::floor(d) == d && !(d >= -9223372036854775808.0)) {
      diagnostics.error(path, "must be at least -2^63 = -9223372036854775808; got " + describe_value(v));
    } else if (std::floor(d) == d) {
      diagnostics.error(path, "must be an integer written with its digits; got " + describe_value(v) +
                                  ", a floating-point literal above 9e15, where not every integer is exact");
    } else {
      diagnostics.error(path, "must be an integer; got " + describe_value(v));
    }
    return false;
  }
  if (!in_range(spec, v.get<double>())) {
    diagnostics.error(path, "must be " + spec.allowed() + "; got " + describe_value(v));
    return false;
  }
  return true;
}

}  // namespace

std::string type_name(ParamType type) {
  switch (type) {
    case ParamType::number: return "number";
    case ParamType::integer: return "integer";
    case ParamType::boolean: return "boolean";
    case ParamType::string: return "string";
    case ParamType::number_list: return "array of numbers";
    case ParamType::string_list: return "array of strings";
    case ParamType::number_map: return "object of numbers";
    case ParamType::number_matrix: return "array of arrays of numbers";
    case ParamType::object: return "object";
    case ParamType::object_list: return "array of objects";
  }
  return "?";
}

std::string ParamSpec::allowed() const {
  if (!choices.empty()) return "one of: " + join(choices);
  std::string prefix = (type == ParamType::number_list || type == ParamType::number_map ||
                        type == ParamType::number_matrix)
                           ? std::string("each ")
                           : std::string();
  if (min && max) {
    return prefix + "in " + (min_open ? "(" : "[") + format_number(*min) + ", " +
           format_number(*max) + (max_open ? ")" : "]");
  }
  if (min) return prefix + (min_open ? "> " : ">= ") + format_number(*min);
  if (max) return prefix + (max_open ? "< " : "<= ") + format_number(*max);
  return "";
}

namespace {

void wrong_type(const ParamSpec& spec, const json& value, const std::string& path, Diagnostics& diagnostics) {
  diagnostics.error(path, "must be " + type_name(spec.type) + "; got " + json_kind(value) + " " +
                              describe_value(value));
}

/// A list, map or matrix: false (reported) unless `value` is that container (`is_container`);
/// reports fewer entries than min_items.
bool check_container(const ParamSpec& spec, const json& value, bool is_container, const std::string& path,
                     Diagnostics& diagnostics) {
  if (!is_container) {
    wrong_type(spec, value, path, diagnostics);
    return false;
  }
  const std::size_t n = value.size();
  if (spec.min_items && n < *spec.min_items) {
    diagnostics.error(path, "must have at least " + std::to_string(*spec.min_items) +
                                " entries; got " + std::to_string(n));
  }
  return true;
}

void check_string(const ParamSpec& spec, const json& value, const std::string& path, Diagnostics& diagnostics) {
  if (!value.is_string()) {
    wrong_type(spec, value, path, diagnostics);
  } else if (!spec.choices.empty() &&
             std::find(spec.choices.begin(), spec.choices.end(), value.get<std::string>()) == spec.choices.end()) {
    diagnostics.error(path, "must be " + spec.allowed() + "; got " + describe_value(value) +
                                did_you_mean(value.get<std::string>(), spec.choices));
  }
}

/// The rows of a number_matrix: arrays of numbers, each as long as row 0.
void check_matrix_rows(const ParamSpec& spec, const json& value, const std::string& path, Diagnostics& diagnostics) {
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::string row_path = pointer_append(path, i);
    if (!value[i].is_array()) {
      diagnostics.error(row_path, "must be an array of numbers (a matrix row); got " + describe_value(value[i]));
      continue;
    }
    if (value[i].size() != value[0].size()) {
      diagnostics.error(row_path, "has " + std::to_string(value[i].size()) + " entries; row 0 has " +
                                      std::to_string(value[0].size()));
    }
    for (std::size_t j = 0; j < value[i].size(); ++j) {
      check_number(spec, value[i][j], pointer_append(row_path, j), false, diagnostics);
    }
  }
}

}  // namespace

bool check_value(const ParamSpec& spec, const json& value, const std::string& path,
                 Diagnostics& diagnostics) {
  if (value.is_null() && spec.nullable) return true;
  const std::size_t before = diagnostics.size();
  switch (spec.type) {
    case ParamType::number:
    case ParamType::integer:
      check_number(spec, value, path, spec.type == ParamType::integer, diagnostics);
      break;
    case ParamType::boolean:
      if (!value.is_boolean()) wrong_type(spec, value, path, diagnostics);
      break;
    case ParamType::string:
      check_string(spec, value, path, diagnostics);
      break;
    case ParamType::number_list:
      if (!check_container(spec, value, value.is_array(), path, diagnostics)) break;
      for (std::size_t i = 0; i < value.size(); ++i) {
        check_number(spec, value[i], pointer_append(path, i), false, diagnostics);
      }
      break;
    case ParamType::string_list:
      if (!check_container(spec, value, value.is_array(), path, diagnostics)) break;
      for (std::size_t i = 0; i < value.size(); ++i) {
        if (!value[i].is_string()) {
          diagnostics.error(pointer_append(path, i), "must be a string; got " + json_kind(value[i]));
        }
      }
      break;
    case ParamType::number_map:
      if (!check_container(spec, value, value.is_object(), path, diagnostics)) break;
      for (const auto& [key, item] : value.items()) {
        check_number(spec, item, pointer_append(path, key), false, diagnostics);
      }
      break;
    case ParamType::number_matrix:
      if (check_container(spec, value, value.is_array(), path, diagnostics)) {
        check_matrix_rows(spec, value, path, diagnostics);
      }
      break;
    case ParamType::object:
      if (!value.is_object()) wrong_type(spec, value, path, diagnostics);
      break;
    case ParamType::object_list:
      if (!check_container(spec, value, value.is_array(), path, diagnostics)) break;
      for (std::size_t i = 0; i < value.size(); ++i) {
        if (!value[i].is_object()) {
          diagnostics.error(pointer_append(path, i),
                            "must be an object; got " + json_kind(value[i]) + " " + describe_value(value[i]));
        }
      }
      break;
  }
  return diagnostics.size() == before;
}

void reject_unknown_keys(const json& object, const std::string& path,
                         const std::vector<std::string>& accepted, Diagnostics& diagnostics) {
  for (const auto& [key, value] : object.items()) {
    if (std::find(accepted.begin(), accepted.end(), key) != accepted.end()) continue;
    diagnostics.error(pointer_append(path, key), "unknown key '" + key + "'" +
                                                     did_you_mean(key, accepted) +
                                                     "; accepted: " + join(accepted));
  }
}

ParamSpec& ParamDecl::add(std::string key, ParamType type) {
  ParamSpec spec;
  spec.key = std::move(key);
  spec.type = type;
  if (type == ParamType::integer) spec.unit = "1";  // every count is in unit 1 (theory.md)
  specs_.push_back(std::move(spec));
  return specs_.back();
}

ParamDecl& ParamDecl::check(CrossCheck check) {
  checks_.push_back(std::move(check));
  return *this;
}

std::vector<std::string> ParamDecl::keys() const {
  std::vector<std::string> keys;
  for (const auto& spec : specs_) keys.push_back(spec.key);
  return keys;
}

json ParamDecl::resolve(const json& input, const std::string& path, const ResolveContext& context,
                        Diagnostics& diagnostics, const std::vector<std::string>& reserved) const {
  if (!input.is_object()) {
    diagnostics.error(path, "must be an object; got " + json_kind(input) + " " +
                                describe_value(input));
    return json::object();
  }
  const std::size_t before = diagnostics.size();
  std::vector<std::string> accepted = keys();
  accepted.insert(accepted.end(), reserved.begin(), reserved.end());
  reject_unknown_keys(input, path, accepted, diagnostics);

  json resolved = json::object();
  for (const auto& key : reserved) {
    if (input.contains(key)) resolved[key] = input.at(key);
  }
  for (const auto& spec : specs_) {
    const std::string key_path = pointer_append(path, spec.key);
    if (!input.contains(spec.key)) {
      if (spec.default_value) {
        resolved[spec.key] = *spec.default_value;
      } else {
        diagnostics.error(key_path, "missing required key '" + spec.key + "' (" +
                                        type_name(spec.type) + "): " + spec.doc);
      }
      continue;
    }
    const json& value = input.at(spec.key);
    if (check_value(spec, value, key_path, diagnostics)) {
      // An integer written as 10.0 is stored as 10 so that readers can ask for an integer.
      resolved[spec.key] = (spec.type == ParamType::integer && value.is_number_float())
                               ? json(static_cast<std::int64_t>(value.get<double>()))
                               : value;
    }
  }
  if (diagnostics.size() == before) {
    for (const auto& check : checks_) check(resolved, path, context, diagnostics);
  }
  return resolved;
}

}  // namespace rdea::uq
