#pragma once
/// Parameter sweeps: a study with a /sweep section runs once per design point (a full-factorial
/// or zipped combination of values for chosen JSON pointers, e.g. /fields/alpha/marginal/cov and
/// /fields/alpha/kernel/theta), each point a complete study with its own samples and statistics in
/// DIR/point_KKK, and a sweep summary over the points in DIR/summary.json and DIR/results.h5.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "uq/run/runner.hpp"
#include "uq/study/study.hpp"

namespace rdea::uq {

const ParamDecl& sweep_decl();

/// The most design points a sweep may have (the sobol design's `points` has the same bound).
inline constexpr std::size_t kMaxSweepPoints = 100000;

struct SweepPoint {
  std::vector<nlohmann::json> values;  ///< one per swept pointer
  nlohmann::json document;             ///< the study of this point: values set, /sweep removed
  std::size_t samples = 0;              ///< its sampler's sample count (a sweep may set /sampler)
};

/// /sweep/envelope: the strength envelope over the design points (statistics/strength_envelope.hpp).
struct EnvelopeSpec {
  std::string peak;  ///< scalar output holding each sample's peak σ₁
  double level = 0.95;
  std::size_t resamples = 2000;
  std::uint64_t seed = 0;  ///< the study's: the bootstrap draws are reproducible
};

struct Sweep {
  std::vector<std::string> pointers;
  std::optional<EnvelopeSpec> envelope;  ///< with /sweep/envelope (the one swept pointer is σ₃)
  std::vector<SweepPoint> points;
  std::string dir;  ///< the sweep's output directory; point k writes into dir/point_KKK
};

/// Checks a resolved /sweep section against the resolved study (each pointer must name an existing
/// value outside /sweep and /output); problems go to `diagnostics`.
void check_sweep(const nlohmann::json& resolved_study, Diagnostics& diagnostics);

/// The design points of a resolved study with a non-empty /sweep; throws InputError naming the
/// design point if one of the point studies is invalid.
Sweep expand_sweep(const nlohmann::json& resolved, const Registry& registry, const StudyOverrides& overrides);

struct SweepResult {
  std::vector<RunResult> points;
  nlohmann::json summary;
  bool interrupted = false;
};

/// How one design point's study is run: run_study by default, or the MPI executor.
using PointRunner = std::function<RunResult(Study& study, const RunOptions& options)>;

/// Runs every design point (resuming each with options.resume) and writes the sweep summary.
SweepResult run_sweep(const Sweep& sweep, const Registry& registry, const RunOptions& options,
                      const PointRunner& runner = {});

}  // namespace rdea::uq
