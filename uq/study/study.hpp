#pragma once
/// A study: a JSON document turned into checked, built components. Every key of the file is
/// checked against the declarations, and all problems are reported at once (InputError).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "uq/core/field.hpp"
#include "uq/core/registry.hpp"

namespace rdea::uq {

class Copula;

/// Values given on the command line; they replace the file's before it is checked, so they are
/// validated like the file (e.g. `--samples 0` is reported at /sampler/samples).
struct StudyOverrides {
  std::optional<std::int64_t> samples;  ///< replaces /sampler/samples
  std::optional<std::int64_t> samples_at_once;  ///< replaces /execution/samples_at_once
  std::optional<std::string> out_dir;   ///< replaces /output/dir
  std::optional<std::string> vtk_dir;   ///< replaces /model/vtk_dir (a DEM model's ParaView output)
};

enum class FailurePolicy { skip, retry, abort };

struct ExecutionSettings {
  unsigned samples_at_once = 0;  ///< 0: automatic (runner.hpp, Parallelism)
  FailurePolicy failure_policy = FailurePolicy::skip;
  unsigned retries = 0;  ///< extra attempts of a failed sample under FailurePolicy::retry
};

struct OutputSettings {
  std::string dir;            ///< output directory
  bool figures = true;        ///< write PNG figures after the run (needs python3-matplotlib)
  double checkpoint_s = 30;   ///< interval between rewrites of results.h5 during a run [s]
  bool fsync_always = false;  ///< fsync the journal after every sample, not only periodically
};

struct Study {
  nlohmann::json resolved;  ///< the whole study with every default filled in
  /// The model section as written (its defaults not filled in): a calibration target run with
  /// another model type starts from it, so it gets that model's own defaults.
  nlohmann::json model_as_written;
  /// The registry the study was built with: --resume resolves the journal's study with it again,
  /// so a key a newer rdea added (at its default) does not make the same study look different.
  const Registry* registry = nullptr;
  /// The command-line values it was built with: a driver expanding the study (sweep points,
  /// multi-fidelity levels) applies them to each part.
  StudyOverrides overrides;
  std::string name;
  std::uint64_t seed = 0;
  std::vector<std::string> parameter_names;  ///< uncertain scalar inputs, in file order
  std::vector<std::unique_ptr<Distribution>> parameters;
  /// Dependence among the parameters (/copulas; uq/core/copula.hpp): none, they are independent.
  std::vector<std::shared_ptr<const Copula>> copulas;
  std::unique_ptr<Sampler> sampler;
  FieldSet fields;
  /// Set for a level of a multi-fidelity study (uq/multifidelity/multifidelity.hpp): the fields are prepared at
  /// these points, the union of every level's, and each sample keeps the rows
  /// `shared_field_rows` (this model's field_points()), so all levels see one field per germ.
  std::vector<Point3> shared_field_points;
  std::vector<std::uint32_t> shared_field_rows;
  /// Set for a batch of a reliability study (uq/reliability/): sample i is the point germs[i] of
  /// the germ space instead of the sampler's sample i (needs the mc sampler; uq/core/germ.hpp).
  std::shared_ptr<const std::vector<Germ>> germs;
  std::unique_ptr<Model> model;
  std::vector<std::unique_ptr<Statistic>> statistics;
  ExecutionSettings execution;
  OutputSettings output;
  /// What the study may not want, though it is valid ("path: why"): validate and run print them,
  /// summary.json keeps them (field_warnings in study.cpp).
  std::vector<std::string> warnings;
};

/// The declarations of the study's own sections, for validation and the docs.
const ParamDecl& study_decl();
const ParamDecl& execution_decl();
const ParamDecl& output_decl();
const ParamDecl& field_decl();
const ParamDecl& field_correlation_decl();

/// Parses JSON text. A syntax error becomes an InputError naming line and column with the
/// offending line; duplicate keys (which JSON parsers silently resolve) are reported too.
/// Bounds on what a study file may be: larger or deeper input is refused with an InputError
/// before it is built (it would exhaust memory or the stack).
inline constexpr std::size_t kMaxStudyBytes = 16u << 20;
inline constexpr std::size_t kMaxJsonDepth = 64;

nlohmann::json parse_json_text(std::string_view text, const std::string& source_name);

/// Reads and parses a study file (InputError if it cannot be read or parsed).
nlohmann::json read_study_file(const std::filesystem::path& path);

/// Checks a study document and returns it resolved; every problem is added to `diagnostics`.
nlohmann::json resolve_study(const nlohmann::json& document, const Registry& registry,
                             const StudyOverrides& overrides, Diagnostics& diagnostics);

/// Resolves and builds a study; throws InputError with every problem found.
Study build_study(const nlohmann::json& document, const Registry& registry,
                  const StudyOverrides& overrides = {});

/// Reads, resolves and builds a study file.
Study load_study(const std::filesystem::path& path, const Registry& registry,
                 const StudyOverrides& overrides = {});

}  // namespace rdea::uq
