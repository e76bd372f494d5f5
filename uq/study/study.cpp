#include "uq/study/study.hpp"

#include "uq/core/copula.hpp"
#include "uq/study/copula_section.hpp"
#include "uq/core/driver.hpp"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>


namespace rdea::uq {

using nlohmann::json;

namespace {

/// Names become HDF5 dataset names and column headers: keep them plain.
bool valid_name(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  if (!(std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_')) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

void check_names(const json& object, const std::string& path, const std::string& what,
                 Diagnostics& diagnostics) {
  if (!object.is_object()) return;
  for (const auto& [key, value] : object.items()) {
    if (!valid_name(key)) {
      diagnostics.error(pointer_append(path, key),
                        "invalid " + what + " name '" + key +
                            "': use 1-64 letters, digits or '_', starting with a letter or '_'");
    }
  }
}

ParamDecl make_study_decl() {
  ParamDecl d;
  d.add("name", ParamType::string).with_default("study").with_doc(
      "Short name of the study, used in reports and the default output directory.");
  d.add("description", ParamType::string).with_default("").with_doc(
      "Free text describing the study.");
  d.add("seed", ParamType::integer).at_least(0).with_doc(
      "Study seed; sample i draws only from streams derived from (seed, i).");
  d.add("parameters", ParamType::object).with_default(json::object()).with_doc(
      "Uncertain scalar inputs: name -> distribution object {\"type\": ..., ...}.");
  d.add("copulas", ParamType::object_list).optional().with_doc(
      "Dependent parameters: [{\"type\": gaussian|clayton|gumbel|frank, \"parameters\": [names], ...}], each "
      "parameter keeping its own distribution as marginal (see the copulas section; docs/theory.md).");
  d.add("sampler", ParamType::object).with_doc(
      "How samples are placed: {\"type\": sampler name, ...}.");
  d.add("fields", ParamType::object).with_default(json::object()).with_doc(
      "Random fields: name -> {\"kernel\": ..., \"generator\": ..., \"marginal\": ...} (see the field section).");
  d.add("field_correlations", ParamType::object_list).with_default(json::array()).with_doc(
      "Cross-correlated fields: [{\"fields\": [names], \"matrix\": [[...]]}] (see that section).");
  d.add("model", ParamType::object).with_doc(
      "The model evaluated per sample: {\"type\": model name, ...}.");
  d.add("statistics", ParamType::object_list).with_default(json::array()).with_doc(
      "Statistics added to each scalar output's summary: [{\"type\": statistic name, ...}].");
  d.add("execution", ParamType::object).with_default(json::object()).with_doc(
      "How the study runs (see the execution section).");
  d.add("output", ParamType::object).with_default(json::object()).with_doc(
      "What the study writes and where (see the output section).");
  d.add("convergence", ParamType::object).optional().with_doc(
      "Stop early once chosen statistics are precise enough (see the convergence section).");
  d.add("sweep", ParamType::object).optional().with_doc(
      "Run the study once per design point of chosen parameters (see the sweep section).");
  d.add("multifidelity", ParamType::object).optional().with_doc(
      "Estimate the model's means from several levels of fidelity (MFMC or MLMC; see the multifidelity sections; "
      "docs/theory.md).");
  d.add("calibration", ParamType::object).optional().with_doc(
      "Make this study a calibration, run by `rdea calibrate`: free parameters, targets, method "
      "(see the calibration sections; docs/calibration.md).");
  d.add("bayesian", ParamType::object).optional().with_doc(
      "Make this study a Bayesian calibration to measured data, run by `rdea calibrate`: the posterior of free "
      "parameters, random fields' COV and theta among them (see the bayesian sections; docs/calibration.md).");
  d.add("reliability", ParamType::object).optional().with_doc(
      "Make this study a reliability analysis: the probability that an output falls below (above) a threshold, by "
      "subset simulation, FORM/SORM or importance sampling (see the reliability section; docs/reliability-analysis.md).");
  return d;
}

ParamDecl make_execution_decl() {
  ParamDecl d;
  d.add("samples_at_once", ParamType::integer).at_least(0).at_most(1024).with_default(0)
      .with_doc("Samples evaluated at once by a thread pool; results do not depend on it (its old name, threads, still reads; a DEM model's own /model/threads are the OpenMP threads inside one sample). 0: automatic — as many "
                "as the cores this process may use (and samples to run), and a model that can split one sample "
                "over threads (dem.ucs with threads 0) gets the cores other samples leave idle; the choice is "
                "printed and stored in summary.json (execution).");
  d.add("failure_policy", ParamType::string).one_of({"skip", "retry", "abort"}).with_default("skip")
      .with_doc("A failed sample: 'skip' records it and goes on; 'retry' runs it again up to 'retries' times "
                "(helps transient failures only: a sample's inputs and streams do not change); 'abort' stops "
                "the study after the samples in flight, keeping all results.");
  d.add("retries", ParamType::integer).at_least(0).at_most(100).with_default(2)
      .with_doc("Extra attempts per failed sample under failure_policy 'retry'.");
  return d;
}

ParamDecl make_output_decl() {
  ParamDecl d;
  d.add("dir", ParamType::string).optional().with_doc(
      "Output directory (default out/NAME); `rdea run --out` replaces it.");
  d.add("figures", ParamType::boolean).with_default(true).with_doc(
      "Write PNG figures after the run (needs Debian's python3-matplotlib).");
  d.add("checkpoint_s", ParamType::number).with_unit("s").above(0).with_default(30.0).with_doc(
      "Interval between rewrites of results.h5 while the study runs.");
  d.add("fsync", ParamType::string).one_of({"periodic", "always"})
      .with_default("periodic")
      .with_doc("'always': fsync the journal after every sample (survives power loss); "
                "'periodic': at most once a second (survives a killed process).");
  return d;
}

ParamDecl make_field_decl() {
  ParamDecl d;
  d.add("kernel", ParamType::object).with_doc(
      "Correlation kernel with its scale of fluctuation: {\"type\": kernel name, \"theta\": ...}.");
  d.add("generator", ParamType::object).with_default(json{{"type", "auto"}}).with_doc(
      "Standard Gaussian field generator: {\"type\": field generator name, ...}.");
  d.add("marginal", ParamType::object)
      .with_default(json{{"type", "normal"}, {"mean", 0.0}, {"std", 1.0}})
      .with_doc("Distribution of the field's values: x = F^-1(Phi(g)), {\"type\": distribution name, ...}.");
  d.add("germ", ParamType::string).one_of({"random", "lhs"}).with_default("random").with_doc(
      "Independent normals of the generator: 'random' (Monte Carlo) or 'lhs' (each one Latin-hypercube stratified "
      "across the study's samples; such a study cannot grow on --resume).");
  return d;
}

/// Line and column (1-based) of byte offset `offset` of `text`.
std::pair<std::size_t, std::size_t> line_column(std::string_view text, std::size_t offset) {
  offset = std::min(offset, text.size());
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return {line, column};
}

std::string line_text(std::string_view text, std::size_t line) {
  std::size_t start = 0;
  for (std::size_t l = 1; l < line && start < text.size(); ++l) {
    start = text.find('\n', start);
    if (start == std::string_view::npos) return {};
    ++start;
  }
  const std::size_t end = text.find('\n', start);
  return std::string(text.substr(start, end == std::string_view::npos ? text.size() - start : end - start));
}

ParamDecl make_field_correlation_decl() {
  ParamDecl d;
  d.add("fields", ParamType::string_list).with_min_items(2).with_doc(
      "Names of the correlated fields (keys of /fields); they must share kernel and generator.");
  d.add("matrix", ParamType::number_matrix).with_unit("1").at_least(-1).at_most(1).with_doc(
      "Correlation matrix of their Gaussian parts, in the order of 'fields': symmetric, unit "
      "diagonal, positive definite.");
  return d;
}

/// Lower Cholesky factor of a symmetric m × m matrix (row-major); empty if it is not positive
/// definite. Tiny matrices (a few fields): plain loops.
std::vector<double> cholesky_factor(const std::vector<double>& a, std::size_t m) {
  std::vector<double> l(m * m, 0.0);
  for (std::size_t i = 0; i < m; ++i) {
    for (std::size_t j = 0; j <= i; ++j) {
      double sum = a[i * m + j];
      for (std::size_t k = 0; k < j; ++k) sum -= l[i * m + k] * l[j * m + k];
      if (i == j) {
        if (!(sum > 1e-12)) return {};
        l[i * m + i] = std::sqrt(sum);
      } else {
        l[i * m + j] = sum / l[j * m + j];
      }
    }
  }
  return l;
}

void check_field_correlation(const json& c, const std::string& path, const json& fields, Diagnostics& diagnostics) {
  const auto names = c["fields"].get<std::vector<std::string>>();
  const auto& matrix = c["matrix"];
  const std::size_t m = names.size();
  std::set<std::string> seen;
  for (std::size_t i = 0; i < m; ++i) {
    const std::string p = pointer_append(pointer_append(path, "fields"), i);
    if (!fields.contains(names[i])) {
      std::vector<std::string> known;
      for (const auto& [key, value] : fields.items()) known.push_back(key);
      diagnostics.error(p, "no field named '" + names[i] + "' in /fields" + did_you_mean(names[i], known) +
                               "; defined: " + join(known));
      return;
    }
    if (!seen.insert(names[i]).second) {
      diagnostics.error(p, "field '" + names[i] + "' is listed twice");
      return;
    }
    const json& first = fields[names[0]];
    const json& field = fields[names[i]];
    if (field.value("kernel", json()) != first.value("kernel", json()) ||
        field.value("generator", json()) != first.value("generator", json())) {
      diagnostics.error(p, "field '" + names[i] + "' has another kernel or generator than '" + names[0] +
                               "'; correlated fields share one kernel and generator (linear model of "
                               "coregionalization)");
      return;
    }
  }
  if (matrix.size() != m || (m > 0 && matrix[0].size() != m)) {
    diagnostics.error(pointer_append(path, "matrix"), "must be " + std::to_string(m) + " x " + std::to_string(m) +
                                                          " (one row and column per field)");
    return;
  }
  if (!check_correlation_entries(matrix, pointer_append(path, "matrix"), diagnostics)) return;
  std::vector<double> a(m * m);
  for (std::size_t i = 0; i < m; ++i) {
    for (std::size_t j = 0; j < m; ++j) a[i * m + j] = matrix[i][j].get<double>();
  }
  if (cholesky_factor(a, m).empty()) {
    diagnostics.error(pointer_append(path, "matrix"),
                      "is not positive definite: no set of fields can have these correlations "
                      "(check for inconsistent entries such as rho_12 = rho_13 = 0.9, rho_23 = -0.9)");
  }
}

}  // namespace

const ParamDecl& study_decl() {
  static const ParamDecl d = make_study_decl();
  return d;
}
const ParamDecl& execution_decl() {
  static const ParamDecl d = make_execution_decl();
  return d;
}
const ParamDecl& output_decl() {
  static const ParamDecl d = make_output_decl();
  return d;
}
const ParamDecl& field_decl() {
  static const ParamDecl d = make_field_decl();
  return d;
}
const ParamDecl& field_correlation_decl() {
  static const ParamDecl d = make_field_correlation_decl();
  return d;
}

namespace {

/// Thrown by the parser callback at kMaxJsonDepth levels.
struct TooDeep {};

/// Tracks the path being parsed to report duplicate keys, which nlohmann-json (like most
/// parsers) resolves silently by keeping the last one.
class KeyTracker {
 public:
  /// The parser callback's work; every value is kept.
  bool on_event(json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        begin_element();
        // Bounded here, while parsing: copying or printing a value nested 10^5 deep overflows the stack.
        if (frames_.size() >= kMaxJsonDepth) throw TooDeep{};
        frames_.push_back(Frame{event == json::parse_event_t::array_start, 0, {}, {}});
        break;
      case json::parse_event_t::key: {
        Frame& top = frames_.back();
        top.key = parsed.get<std::string>();
        if (!top.keys.insert(top.key).second) {
          duplicates_.push_back({pointer_append(path(frames_.size() - 1), top.key),
                                 "duplicate key '" + top.key + "': JSON keeps only the last one"});
        }
        break;
      }
      case json::parse_event_t::value:
        begin_element();
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        frames_.pop_back();
        break;
    }
    return true;
  }

  /// JSON pointer made of the first `levels` open containers' tokens.
  std::string path(std::size_t levels) const {
    std::string path;
    for (std::size_t i = 0; i < frames_.size() && i < levels; ++i) path = pointer_append(path, token(frames_[i]));
    return path;
  }
  std::string current_path() const { return path(frames_.size()); }
  const std::vector<InputIssue>& duplicates() const { return duplicates_; }

 private:
  struct Frame {
    bool array = false;
    std::size_t next_index = 0;
    std::string key;
    std::set<std::string> keys;
  };
  static std::string token(const Frame& f) {
    return f.array ? std::to_string(f.next_index == 0 ? 0 : f.next_index - 1) : f.key;
  }
  void begin_element() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().next_index;
  }
  std::vector<Frame> frames_;
  std::vector<InputIssue> duplicates_;
};

/// "SOURCE:LINE:COLUMN: malformed JSON: ...", with the line and a caret under the column.
[[noreturn]] void throw_malformed(std::string_view text, const std::string& source_name,
                                  const json::parse_error& e) {
  // nlohmann's byte is 1-based and points at the last character read.
  const auto [line, column] = line_column(text, e.byte == 0 ? 0 : e.byte - 1);
  // Drop nlohmann's "[json.exception...] parse error at line L, column C: " prefix.
  std::string detail = e.what();
  const auto at = detail.find("column ");
  const auto colon = at == std::string::npos ? at : detail.find(": ", at);
  if (colon != std::string::npos) detail = detail.substr(colon + 2);
  std::ostringstream msg;
  msg << source_name << ":" << line << ":" << column << ": malformed JSON: " << detail;
  const std::string source_line = line_text(text, line);
  if (!source_line.empty()) {
    msg << "\n    " << source_line << "\n    " << std::string(column > 0 ? column - 1 : 0, ' ') << "^";
  }
  throw InputError("", msg.str());
}

}  // namespace

json parse_json_text(std::string_view text, const std::string& source_name) {
  KeyTracker tracker;
  json::parser_callback_t callback = [&](int, json::parse_event_t event, json& parsed) {
    return tracker.on_event(event, parsed);
  };
  json document;
  try {
    document = json::parse(text.begin(), text.end(), callback);
  } catch (const json::parse_error& e) {
    throw_malformed(text, source_name, e);
  } catch (const TooDeep&) {
    throw InputError(tracker.path(4), "JSON nested deeper than " + std::to_string(kMaxJsonDepth) +
                                          " levels (a study needs fewer than 10); the value starting here is refused");
  } catch (const json::out_of_range& e) {
    // A number too large for a double (1e999): the callback has seen its key, so name the path.
    throw InputError(tracker.current_path(), "must be a finite number; got a value beyond the range of a double (" +
                                                 std::string(e.what()).substr(std::string(e.what()).find(']') + 2) +
                                                 ")");
  }
  if (!tracker.duplicates().empty()) throw InputError(tracker.duplicates());
  return document;
}


json read_study_file(const std::filesystem::path& path) {
  // A study is a small text file: a device, pipe or directory (/dev/zero) would be read forever.
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
    throw InputError("", "'" + path.string() + "' is not a regular file; a study is a JSON file");
  }
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxStudyBytes) {
    throw InputError("", "study file '" + path.string() + "' has " + std::to_string(size) + " bytes; at most " +
                             std::to_string(kMaxStudyBytes) + " (16 MiB) are read");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("", "cannot read study file '" + path.string() + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_json_text(text.str(), path.string());
}

namespace {

/// /execution/threads was the name of /execution/samples_at_once: it is read as that key, and
/// giving both is an error (which one was meant?).
void accept_old_execution_key(json& execution, Diagnostics& diagnostics) {
  if (!execution.is_object() || !execution.contains("threads")) return;
  if (execution.contains("samples_at_once")) {
    diagnostics.error("/execution/threads", "is the old name of /execution/samples_at_once; give only samples_at_once");
    return;
  }
  execution["samples_at_once"] = execution["threads"];
  execution.erase("threads");
}

bool used_old_execution_key(const json& document) {
  return document.is_object() && document.contains("execution") && document["execution"].is_object() &&
         document["execution"].contains("threads") && !document["execution"].contains("samples_at_once");
}

/// The command line's --samples, --samples-at-once, --out and --vtk-dir written into the document.
json apply_overrides(json doc, const StudyOverrides& overrides) {
  auto override_key = [&](const char* section, const char* key, const json& value) {
    if (!doc.contains(section)) doc[section] = json::object();
    if (doc[section].is_object()) doc[section][key] = value;
  };
  if (overrides.samples) override_key("sampler", "samples", *overrides.samples);
  if (overrides.samples_at_once) override_key("execution", "samples_at_once", *overrides.samples_at_once);
  if (overrides.out_dir) override_key("output", "dir", *overrides.out_dir);
  if (overrides.vtk_dir) override_key("model", "vtk_dir", *overrides.vtk_dir);
  return doc;
}

/// The parameter and field names, as written, that components may refer to while resolving.
ResolveContext names_context(const json& doc) {
  ResolveContext context;
  if (doc.contains("parameters") && doc["parameters"].is_object()) {
    for (const auto& [key, value] : doc["parameters"].items()) context.parameter_names.push_back(key);
  }
  if (doc.contains("fields") && doc["fields"].is_object()) {
    for (const auto& [key, value] : doc["fields"].items()) context.field_names.push_back(key);
  }
  return context;
}

void resolve_sampler(json& resolved, const Registry& registry, const StudyOverrides& overrides,
                     const ResolveContext& context, Diagnostics& diagnostics) {
  resolved["sampler"] = registry.resolve(Kind::sampler, resolved["sampler"], "/sampler", context, diagnostics);
  if (overrides.samples && !resolved["sampler"].empty() && !resolved["sampler"].contains("samples")) {
    diagnostics.error("/sampler", "--samples given, but sampler '" + resolved["sampler"].value("type", std::string()) +
                                      "' takes no 'samples'");
  }
}

/// One /fields entry: its own keys, then its kernel, generator and marginal.
json resolve_field(const json& value, const std::string& path, const Registry& registry,
                   const ResolveContext& context, Diagnostics& diagnostics) {
  json field = field_decl().resolve(value, path, context, diagnostics, {});
  if (field.contains("kernel")) {
    field["kernel"] = registry.resolve(Kind::kernel, field["kernel"], pointer_append(path, "kernel"), context,
                                       diagnostics);
  }
  if (field.contains("generator")) {
    field["generator"] = registry.resolve(Kind::field_generator, field["generator"],
                                          pointer_append(path, "generator"), context, diagnostics);
  }
  if (field.contains("marginal")) {
    field["marginal"] = registry.resolve(Kind::distribution, field["marginal"], pointer_append(path, "marginal"),
                                         context, diagnostics);
  }
  return field;
}

void resolve_field_correlations(json& resolved, const ResolveContext& context, Diagnostics& diagnostics) {
  std::set<std::string> used;
  for (std::size_t i = 0; i < resolved["field_correlations"].size(); ++i) {
    const std::string path = pointer_append("/field_correlations", i);
    json& c = resolved["field_correlations"][i];
    const std::size_t before = diagnostics.size();
    c = field_correlation_decl().resolve(c, path, context, diagnostics, {});
    if (diagnostics.size() != before) continue;
    check_field_correlation(c, path, resolved["fields"], diagnostics);
    for (const auto& name : c["fields"]) {
      if (!used.insert(name.get<std::string>()).second) {
        diagnostics.error(pointer_append(path, "fields"),
                          "field '" + name.get<std::string>() + "' is in two correlation groups; merge them");
      }
    }
  }
}

void resolve_statistics(json& statistics, const Registry& registry, const ResolveContext& context,
                        Diagnostics& diagnostics) {
  std::set<std::string> seen;
  for (std::size_t i = 0; i < statistics.size(); ++i) {
    const std::string path = pointer_append("/statistics", i);
    json& stat = statistics[i];
    stat = registry.resolve(Kind::statistic, stat, path, context, diagnostics);
    if (stat.contains("type") && !seen.insert(stat["type"].get<std::string>()).second) {
      diagnostics.error(pointer_append(path, "type"), "statistic '" + stat["type"].get<std::string>() +
                                                          "' is listed twice; give it once with all its options");
    }
  }
}

/// What makes `text` unusable as (part of) a path rdea writes and records: a control character
/// (NUL cuts a C path short, so the directory made is not the one the journal names) or bytes
/// that are not UTF-8 (the journal's JSON header cannot hold them). "" when it is fine; else the
/// text shown with such bytes escaped, and why.
std::string path_text_problem(const std::string& text) {
  std::string shown;
  bool control = false, invalid = false;
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    std::size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    for (std::size_t k = 1; len > 0 && k < len; ++k) {
      if (i + k >= text.size() || (static_cast<unsigned char>(text[i + k]) >> 6) != 0x2) len = 0;
    }
    char escaped[16];
    if (len == 0) {
      invalid = true;
      std::snprintf(escaped, sizeof escaped, "\\x%02X", c);
      shown += escaped;
      ++i;
    } else if (c < 0x20 || c == 0x7F) {
      control = true;
      std::snprintf(escaped, sizeof escaped, "\\u%04X", c);
      shown += escaped;
      ++i;
    } else {
      shown += text.substr(i, len);
      i += len;
    }
  }
  if (!control && !invalid) return "";
  return "'" + shown + "' " + (invalid ? "is not UTF-8" : "holds a control character") +
         (control && invalid ? " and holds a control character" : "") +
         ": a directory name must be printable UTF-8 (the journal records it as JSON text, and a NUL would cut the "
         "path short)";
}

/// The name is the default output directory out/NAME: it must stay inside out/ (sweep points and
/// calibration evaluations are NAME/point_K, so '/' between parts is allowed).
void check_study_name(const std::string& name, Diagnostics& diagnostics) {
  if (const std::string why = path_text_problem(name); !why.empty()) {
    diagnostics.error("/name", why + " (it names the default output directory out/NAME)");
    return;
  }
  bool escapes = name.empty() || name.front() == '/';
  for (std::size_t at = 0; at <= name.size() && !escapes;) {
    const std::size_t end = std::min(name.find('/', at), name.size());
    const std::string part = name.substr(at, end - at);
    escapes = part == ".." || part == "." || part.empty();
    at = end + 1;
  }
  if (escapes) {
    diagnostics.error("/name", "'" + name + "' is not a relative path inside out/ (it names the default output "
                               "directory out/NAME): no leading '/', no empty, '.' or '..' parts");
  }
}

void resolve_output(json& resolved, const ResolveContext& context, Diagnostics& diagnostics) {
  json output = output_decl().resolve(resolved["output"], "/output", context, diagnostics, {});
  if (output.contains("dir") && output["dir"].is_null() && resolved.contains("name")) {
    output["dir"] = "out/" + resolved["name"].get<std::string>();
  }
  if (output.contains("dir") && output["dir"].is_string() && output["dir"].get<std::string>().empty()) {
    diagnostics.error("/output/dir", "must not be empty");
  }
  // Refused before anything is created (a lock and an empty journal were left that --resume could
  // not read). A bad name is said at /name; its default out/NAME is not said twice.
  if (output.contains("dir") && output["dir"].is_string() && !(resolved.contains("name") && resolved["name"].is_string() &&
                                                                output["dir"] == "out/" + resolved["name"].get<std::string>())) {
    if (const std::string why = path_text_problem(output["dir"].get<std::string>()); !why.empty()) {
      diagnostics.error("/output/dir", why + " (--out replaces /output/dir)");
    }
  }
  resolved["output"] = output;
}

}  // namespace

json resolve_study(const json& document, const Registry& registry, const StudyOverrides& overrides,
                   Diagnostics& diagnostics) {
  if (!document.is_object()) {
    diagnostics.error("", "a study must be a JSON object; got " + describe_value(document));
    return json::object();
  }
  // The old key is renamed first, so that the command line's --samples-at-once replaces it as it
  // replaces the new one.
  json doc = document;
  if (doc.contains("execution")) accept_old_execution_key(doc["execution"], diagnostics);
  doc = apply_overrides(std::move(doc), overrides);
  ResolveContext context = names_context(doc);

  json resolved = study_decl().resolve(doc, "", context, diagnostics, {});
  // Sections that passed their type check are now resolved one level deeper.
  if (resolved.contains("parameters")) {
    check_names(resolved["parameters"], "/parameters", "parameter", diagnostics);
    for (auto& [key, value] : resolved["parameters"].items()) {
      value = registry.resolve(Kind::distribution, value, pointer_append("/parameters", key), context, diagnostics);
    }
  }
  if (resolved.contains("sampler")) resolve_sampler(resolved, registry, overrides, context, diagnostics);
  if (resolved.contains("fields")) {
    check_names(resolved["fields"], "/fields", "field", diagnostics);
    for (auto& [key, value] : resolved["fields"].items()) {
      value = resolve_field(value, pointer_append("/fields", key), registry, context, diagnostics);
    }
  }
  if (resolved.contains("field_correlations") && resolved.contains("fields")) {
    resolve_field_correlations(resolved, context, diagnostics);
  }
  if (resolved.contains("model")) {
    resolved["model"] = registry.resolve(Kind::model, resolved["model"], "/model", context, diagnostics);
  }
  if (resolved.contains("sampler")) context.sampler = resolved["sampler"];
  if (resolved.contains("statistics")) resolve_statistics(resolved["statistics"], registry, context, diagnostics);
  resolve_copulas(resolved, context, diagnostics);
  if (resolved.contains("execution")) {
    resolved["execution"] = execution_decl().resolve(resolved["execution"], "/execution", context, diagnostics, {});
  }
  if (resolved.contains("name") && resolved["name"].is_string()) {
    check_study_name(resolved["name"].get<std::string>(), diagnostics);
  }
  if (resolved.contains("output")) resolve_output(resolved, context, diagnostics);
  // The study kinds' sections (/convergence, /sweep, /multifidelity, /calibration): each driver resolves its own.
  for (const auto& driver : registry.drivers()) driver->resolve(resolved, registry, context, overrides, diagnostics);
  return resolved;
}


namespace {

/// What factories may look up: the resolved names, sampler and output directory.
ResolveContext built_context(json& resolved) {
  ResolveContext context;
  for (const auto& [key, value] : resolved["parameters"].items()) context.parameter_names.push_back(key);
  for (const auto& [key, value] : resolved["fields"].items()) context.field_names.push_back(key);
  context.sampler = resolved["sampler"];
  if (resolved.contains("seed") && resolved["seed"].is_number_integer()) context.seed = resolved["seed"].get<std::uint64_t>();
  context.parameters = resolved["parameters"];
  if (resolved.contains("output") && resolved["output"].contains("dir") && resolved["output"]["dir"].is_string()) {
    context.output_dir = resolved["output"]["dir"].get<std::string>();
  }
  return context;
}

/// Runs `make`; factories may still reject a combination only they can judge, so their input
/// errors are collected (under `path` where they name none) rather than thrown.
template <class Make>
void collecting(const std::string& path, Diagnostics& diagnostics, Make&& make) {
  try {
    make();
  } catch (const InputError& e) {
    for (const auto& issue : e.issues()) diagnostics.error(issue.path.empty() ? path : issue.path, issue.message);
  }
}

// Named copies, not structured bindings, in the loops below: lambdas capture those only from
// C++20 compilers that implement P1091 (not clang 14, which builds the fuzz and tsan presets).

void build_parameters(Study& study, json& resolved, const Registry& registry, const ResolveContext& context,
                      Diagnostics& diagnostics) {
  for (const auto& item : resolved["parameters"].items()) {
    const std::string key = item.key();
    const json& value = item.value();
    const std::string path = pointer_append("/parameters", key);
    collecting(path, diagnostics, [&] {
      study.parameter_names.push_back(key);
      study.parameters.push_back(registry.make_distribution(value, path, context));
    });
  }
}

void build_fields(Study& study, json& resolved, const Registry& registry, const ResolveContext& context,
                  Diagnostics& diagnostics) {
  for (const auto& item : resolved["fields"].items()) {
    const std::string key = item.key();
    const json& value = item.value();
    const std::string path = pointer_append("/fields", key);
    collecting(path, diagnostics, [&] {
      FieldDefinition field;
      field.name = key;
      field.kernel = registry.make_kernel(value["kernel"], pointer_append(path, "kernel"), context);
      field.generator = registry.make_field_generator(value["generator"], pointer_append(path, "generator"), context);
      field.marginal = registry.make_distribution(value["marginal"], pointer_append(path, "marginal"), context);
      field.stratified = value["germ"] == "lhs";
      study.fields.add(std::move(field));
    });
  }
}

/// The fft generator interpolates its grid trilinearly: exact enough for a smooth kernel, but the
/// exponential's (and a Matérn's of ν < 2) correlation comes out up to +0.10 too high at 12 grid
/// nodes per θ and +0.175 at 6 (docs/theory.md "grid → points"). Valid, but rarely what is meant.
void add_field_warnings(Study& study, const json& resolved) {
  for (const auto& [name, field] : resolved["fields"].items()) {
    if (field["generator"]["type"] != "fft") continue;
    const std::string kernel = field["kernel"]["type"].get<std::string>();
    const bool rough = kernel == "exponential" || (kernel == "matern" && field["kernel"]["nu"].get<double>() < 2.0);
    if (!rough) continue;
    study.warnings.push_back(pointer_append(pointer_append("/fields", name), "generator") + ": fft with the " + kernel +
                             " kernel, which is not smooth at 0: its trilinear interpolation over-correlates by up to "
                             "+0.10 at 12 grid nodes per theta (points_per_theta; +0.175 at 6), docs/theory.md "
                             "'grid -> points'; use mlem (or cholesky) for this kernel");
  }
}

/// The correlation groups, checked when resolved: field indices and the Cholesky factor.
void build_field_correlations(Study& study, json& resolved) {
  const auto field_names = study.fields.names();
  for (const auto& c : resolved["field_correlations"]) {
    FieldCorrelation correlation;
    std::vector<double> a;
    for (const auto& name : c["fields"]) {
      correlation.fields.push_back(static_cast<std::size_t>(
          std::find(field_names.begin(), field_names.end(), name.get<std::string>()) - field_names.begin()));
    }
    for (const auto& row : c["matrix"]) {
      for (const auto& v : row) a.push_back(v.get<double>());
    }
    correlation.cholesky = cholesky_factor(a, correlation.fields.size());
    study.fields.add(std::move(correlation));
  }
}

/// Correlation and regression look variables up by name among parameters and outputs: a shared
/// name would silently stand for the parameter.
void check_output_names(const Study& study, json& resolved, Diagnostics& diagnostics) {
  for (const auto& o : study.model->outputs()) {
    if (std::find(study.parameter_names.begin(), study.parameter_names.end(), o.name) != study.parameter_names.end()) {
      diagnostics.error(pointer_append("/parameters", o.name),
                        "is also the name of an output of model '" + resolved["model"]["type"].get<std::string>() +
                            "'; statistics could not tell them apart: rename the parameter");
    }
  }
}

void check_model_fields(const Study& study, json& resolved, Diagnostics& diagnostics) {
  if (study.model->field_points().empty()) {
    diagnostics.error("/fields", "model '" + resolved["model"]["type"].get<std::string>() +
                                     "' takes no random fields; remove /fields or choose a model that uses them");
  } else {
    // What the generators would refuse at the model's points (sizes, kernels), found here so that
    // validate refuses it too.
    try {
      study.fields.check(study.model->field_points());
    } catch (const InputError& e) {
      for (const auto& issue : e.issues()) diagnostics.error(issue.path, issue.message);
    }
  }
}

/// Statistics relating variables must name outputs or parameters that exist.
void check_statistic_variables(const Study& study, Diagnostics& diagnostics) {
  std::vector<std::string> known = study.model->scalar_names();
  known.insert(known.end(), study.parameter_names.begin(), study.parameter_names.end());
  for (std::size_t i = 0; i < study.statistics.size(); ++i) {
    if (const std::string size = study.statistics[i]->size_problem(known.size()); !size.empty()) {
      diagnostics.error(pointer_append("/statistics", i), size);
    }
    for (const auto& name : study.statistics[i]->variables()) {
      if (std::find(known.begin(), known.end(), name) == known.end()) {
        diagnostics.error(pointer_append("/statistics", i), "no scalar output or parameter named '" + name + "'" +
                                                                did_you_mean(name, known) + "; known: " + join(known));
      }
    }
  }
}

void set_execution_and_output(Study& study, json& resolved) {
  study.execution.samples_at_once = resolved["execution"]["samples_at_once"].get<unsigned>();
  const std::string policy = resolved["execution"]["failure_policy"].get<std::string>();
  study.execution.failure_policy = policy == "abort" ? FailurePolicy::abort
                                   : policy == "retry" ? FailurePolicy::retry
                                                       : FailurePolicy::skip;
  study.execution.retries = resolved["execution"]["retries"].get<unsigned>();
  const json& output = resolved["output"];
  study.output.dir = output["dir"].get<std::string>();
  study.output.figures = output["figures"].get<bool>();
  study.output.checkpoint_s = output["checkpoint_s"].get<double>();
  study.output.fsync_always = output["fsync"].get<std::string>() == "always";
}

}  // namespace

Study build_study(const json& document, const Registry& registry, const StudyOverrides& overrides) {
  Diagnostics diagnostics;
  json resolved = resolve_study(document, registry, overrides, diagnostics);
  diagnostics.throw_if_any();

  Study study;
  study.resolved = resolved;
  study.model_as_written = document.is_object() && document.contains("model") ? document["model"] : json::object();
  study.registry = &registry;
  study.overrides = overrides;
  study.name = resolved["name"].get<std::string>();
  study.seed = resolved["seed"].get<std::uint64_t>();
  const ResolveContext context = built_context(resolved);

  build_parameters(study, resolved, registry, context, diagnostics);
  if (resolved.contains("copulas") && resolved["copulas"].is_array()) {
    study.copulas = build_copulas(resolved["copulas"], study.parameter_names);
  }
  collecting("/sampler", diagnostics,
             [&] { study.sampler = registry.make_sampler(resolved["sampler"], "/sampler", context); });
  build_fields(study, resolved, registry, context, diagnostics);
  add_field_warnings(study, resolved);
  if (used_old_execution_key(document)) {
    study.warnings.push_back("/execution/threads: the old name of /execution/samples_at_once (samples evaluated at once; "
                             "a DEM model's /model/threads are the threads inside one); it still reads");
  }
  build_field_correlations(study, resolved);
  if (study.sampler) study.fields.set_sample_count(study.sampler->size());
  collecting("/model", diagnostics, [&] { study.model = registry.make_model(resolved["model"], "/model", context); });
  if (study.model) check_output_names(study, resolved, diagnostics);
  if (study.model && !study.fields.empty()) check_model_fields(study, resolved, diagnostics);
  for (std::size_t i = 0; i < resolved["statistics"].size(); ++i) {
    const std::string path = pointer_append("/statistics", i);
    collecting(path, diagnostics, [&] {
      study.statistics.push_back(registry.make_statistic(resolved["statistics"][i], path, context));
    });
  }
  for (const auto& driver : registry.drivers()) driver->check_built(study, diagnostics);
  if (study.model) check_statistic_variables(study, diagnostics);
  diagnostics.throw_if_any();

  set_execution_and_output(study, resolved);
  return study;
}


Study load_study(const std::filesystem::path& path, const Registry& registry,
                 const StudyOverrides& overrides) {
  return build_study(read_study_file(path), registry, overrides);
}

}  // namespace rdea::uq
