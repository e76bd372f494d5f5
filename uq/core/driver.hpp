#pragma once
/// One driver per study kind (plain, convergence, sweep, multi-fidelity, calibration, and what
/// comes next: reliability, Bayesian calibration). A driver owns its top-level section of the study
/// file: it declares and resolves it, tells `rdea validate` what the study is, predicts it
/// (`rdea run --estimate`), runs and resumes it, and prints its summary table. The registry holds the
/// drivers in the order they claim a study (the first whose section is present wins), so the kind
/// is decided once, and the CLI is a dispatch over commands (apps/cli.cpp). MUQ gives every
/// sampling algorithm one Run → RunImpl interface in the same way.
///
/// To add a study kind: its driver's .hpp/.cpp under uq/drivers/, its section's key in
/// study_decl() (uq/study/study.cpp) and one add_driver line in uq/register_components.cpp.

#include <cstddef>
#include <filesystem>
#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "uq/core/diagnostics.hpp"
#include "uq/core/params.hpp"

namespace rdea::uq {

class Registry;
struct RunOptions;
struct Study;
struct StudyOverrides;

/// One section of the study file a driver declares, for `rdea describe study` and
/// docs/study-reference.md.
struct SectionDoc {
  std::string pointer;  ///< e.g. "/multifidelity/levels/N"
  std::string intro;    ///< a paragraph before its table in the Markdown reference ("" for none)
  const ParamDecl* decl = nullptr;
};

/// What the command line asked for, so a driver can refuse what does not apply to its kind.
struct CommandLine {
  std::string command;  ///< "run", "validate" or "calibrate"
  bool samples = false;  ///< --samples given
  bool sample = false;   ///< --sample K given
  bool mpi = false;      ///< started by mpirun
};

/// How a driver's run ended; the CLI maps it to the exit code and the resume hint.
enum class RunEnd { finished, interrupted, aborted, all_failed };

struct StudyOutcome {
  std::filesystem::path dir;  ///< the study's output directory
  nlohmann::json summary;     ///< what DIR/summary.json (or calibration.json) holds
  RunEnd end = RunEnd::finished;
  bool has_results = true;    ///< something to plot (a study whose samples all failed has none)
  std::size_t pending = 0;    ///< samples left when interrupted or aborted

  /// A run that either finished or was interrupted (resumable), with results to plot if `has_results`.
  static StudyOutcome of(std::filesystem::path dir, nlohmann::json summary, bool interrupted, bool has_results = true) {
    StudyOutcome o;
    o.dir = std::move(dir);
    o.summary = std::move(summary);
    o.end = interrupted ? RunEnd::interrupted : RunEnd::finished;
    o.has_results = has_results;
    return o;
  }
};

class StudyDriver {
 public:
  virtual ~StudyDriver() = default;

  /// The kind's name: "plain", "convergence", "sweep", "multifidelity", "calibration".
  [[nodiscard]] virtual std::string_view kind() const = 0;
  /// The top-level key it owns ("" for the plain study, which owns none).
  [[nodiscard]] virtual std::string_view section() const = 0;
  /// The command that runs it: "run", or "calibrate" for a calibration.
  [[nodiscard]] virtual std::string_view command() const { return "run"; }
  /// Its sections' declarations in the order the docs show them.
  [[nodiscard]] virtual std::vector<SectionDoc> sections() const { return {}; }

  /// True when this driver runs the resolved study. The plain driver claims every study.
  [[nodiscard]] virtual bool claims(const nlohmann::json& resolved) const {
    return !section().empty() && resolved.contains(std::string(section()));
  }
  /// Resolves its section of `resolved` in place (defaults filled in) and checks it against the
  /// resolved study; a section that is absent or null is removed. Called for every driver by
  /// resolve_study, after the study's own sections, in registry order.
  virtual void resolve(nlohmann::json& resolved, const Registry& registry, const ResolveContext& context,
                       const StudyOverrides& overrides, Diagnostics& diagnostics) const;
  /// Checks that need the built components (e.g. targets that must name scalar outputs).
  virtual void check_built(const Study& study, Diagnostics& diagnostics) const;

  /// What the command line asks that this kind cannot do, as a usage message for exit code 2
  /// ("" when it can do all of it).
  [[nodiscard]] virtual std::string refuse(const CommandLine& command) const;
  /// `rdea validate`'s line after "PATH: ok — " (InputError if an expansion is invalid).
  [[nodiscard]] virtual std::string describe(const Study& study) const = 0;
  /// `rdea run --estimate`: predicts, prints and keeps the prediction; returns an exit code.
  virtual int estimate(Study& study) const;
  /// Runs the study, or resumes it with options.resume, and prints its summary table.
  virtual StudyOutcome run(Study& study, const RunOptions& options) const = 0;
  /// The script under scripts/ that draws its figures.
  [[nodiscard]] virtual std::string_view figures_script() const { return "plot_study.py"; }
};

/// What `command` cannot do with a study that `driver` runs, read from `source`: a calibration given
/// to "run" (`run_hint`: the command that runs it, e.g. "rdea calibrate PATH"), a plain study given to
/// "calibrate", or what the driver itself refuses; "" when it can. Shared by the CLI and the Python module.
std::string refuse_command(const StudyDriver& driver, const CommandLine& command, const std::string& source,
                           const std::string& run_hint);

/// Checks study kinds that run their own sub-studies share: each of `sections` present in
/// `resolved` is reported at /NAME as "<why>; remove /NAME".
void refuse_sections(const nlohmann::json& resolved, std::initializer_list<const char*> sections, const std::string& why,
                     Diagnostics& diagnostics);
/// /sampler/type other than 'mc' is reported with `sampler_why`, and every field with
/// "germ": "lhs" at /fields/NAME/germ with `germ_why`: the kinds whose samples are drawn from
/// each sample's own stream, whatever the count.
void require_own_stream_germs(const nlohmann::json& resolved, const std::string& sampler_why, const std::string& germ_why,
                              Diagnostics& diagnostics);

}  // namespace rdea::uq
