#pragma once
/// Input problems collected across a whole study file, so that a user sees every mistake at once.

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace rdea::uq {

/// One problem with the input, located by a JSON pointer (RFC 6901), e.g. "/model/a".
struct InputIssue {
  std::string path;
  std::string message;
};

/// Collects input issues; code validating a study adds to it and throws once at the end.
class Diagnostics {
 public:
  void error(std::string path, std::string message);
  [[nodiscard]] bool empty() const { return issues_.empty(); }
  [[nodiscard]] std::size_t size() const { return issues_.size(); }
  [[nodiscard]] const std::vector<InputIssue>& issues() const { return issues_; }
  /// Throws InputError holding every issue, if there is any.
  void throw_if_any() const;

 private:
  std::vector<InputIssue> issues_;
};

/// Bad input (a study, a command-line value). The CLI prints what() and exits with code 2.
class InputError : public std::runtime_error {
 public:
  explicit InputError(std::vector<InputIssue> issues);
  InputError(std::string path, std::string message);
  [[nodiscard]] const std::vector<InputIssue>& issues() const { return issues_; }

 private:
  std::vector<InputIssue> issues_;
};

/// Appends one reference token to a JSON pointer, escaping '~' and '/' as RFC 6901 says.
std::string pointer_append(std::string_view base, std::string_view token);
std::string pointer_append(std::string_view base, std::size_t index);

/// The candidate closest to `word` by edit distance, if close enough to be a plausible typo
/// (distance ≤ max(1, |word|/3)); empty otherwise.
std::string closest_match(std::string_view word, const std::vector<std::string>& candidates);

/// " (did you mean 'x'?)" or "" — for messages about unknown names.
std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates);

/// "a, b, c" — for "accepted: ..." lists.
std::string join(const std::vector<std::string>& items, std::string_view separator = ", ");

/// A value as it appears in JSON, shortened to ~60 characters for messages.
std::string describe_value(const nlohmann::json& value);

/// A number for a message: 6 significant digits, exponent form where needed ("%g": 1.5e-09, not
/// std::to_string's 0.000000).
std::string format_g(double value);

}  // namespace rdea::uq
