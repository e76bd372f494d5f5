#pragma once
/// Bayesian calibration to a data set (docs/calibration.md "Bayesian calibration"): given measured
/// values of outputs (say 20 UCS results of one rock), the posterior of free parameters of a study —
/// micro-parameters and the random fields' COV and θ alike — such that the simulated distribution
/// over realizations matches the measured one.
///
/// Method (chosen for a simulator of seconds to minutes per realization): a synthetic likelihood
/// (Wood 2010; Price et al. 2018) — the outputs of the study's realizations at a parameter point are
/// taken as normal (or lognormal), with a mean and a standard deviation that Gaussian-process
/// emulators (uq/metamodels/gaussian_process.hpp) predict between design points — sampled by adaptive
/// Metropolis (uq/bayes/mcmc.hpp). Each design point is a whole study of the study's realizations
/// (one sweep per round, DIR/round_R/point_KKK: journaled and resumable); a round after the first
/// adds points where the previous posterior lies. The emulators' own uncertainty and the design
/// points' sampling noise widen the likelihood rather than being ignored.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "uq/calibration/calibration.hpp"

namespace rdea::uq {

const ParamDecl& bayesian_decl();
const ParamDecl& bayesian_parameter_decl();
const ParamDecl& bayesian_data_decl();
const ParamDecl& bayesian_design_decl();
const ParamDecl& bayesian_mcmc_decl();

/// Resolves /bayesian in place and checks it against the resolved study (pointers name numbers
/// outside /bayesian, /output, /execution, /sweep; at least 5 realizations per design point).
/// Problems go to `diagnostics` with their JSON paths.
void resolve_bayesian(nlohmann::json& resolved, const ResolveContext& context, Diagnostics& diagnostics);

/// The checks that need the built model: every /bayesian/data output is one of its scalar outputs.
void check_bayesian_outputs(const Study& study, Diagnostics& diagnostics);

struct BayesianResult {
  std::filesystem::path dir;
  nlohmann::json summary;  ///< what DIR/bayesian.json holds
  bool interrupted = false;
};

/// Runs the Bayesian calibration of a study with a /bayesian section (build_study checked it).
/// Uses CalibrationOptions for resume, Ctrl-C, --max-wall and progress.
BayesianResult run_bayesian(const Study& study, const Registry& registry, const CalibrationOptions& options);

}  // namespace rdea::uq
