#pragma once
// A one-sample study of a DEM model for the verification tests: the envelope every test of a
// laboratory model writes (seed 5, Monte Carlo, one thread, no figures), run quietly in process,
// and a value read back from its results.h5.

#include <cstddef>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "apps/components.hpp"
#include "uq/store/hdf5_file.hpp"
#include "uq/run/runner.hpp"

namespace rdea::test {

/// Study `name` of `model`, writing to `out` without figures: seed 5, `samples` Monte Carlo samples, one thread.
inline nlohmann::json model_study(const std::string& name, const nlohmann::json& model, const std::filesystem::path& out,
                                  std::size_t samples = 1) {
  return {{"name", name},
          {"seed", 5},
          {"sampler", {{"type", "mc"}, {"samples", samples}}},
          {"model", model},
          {"execution", {{"samples_at_once", 1}}},
          {"output", {{"dir", out.string()}, {"figures", false}}}};
}

/// The registry of every component, built once.
inline const uq::Registry& app_registry() {
  static const auto registry = app::make_registry();
  return registry;
}

/// Builds and runs `study` without a progress display.
inline uq::RunResult run_quietly(const nlohmann::json& study) {
  uq::Study s = uq::build_study(study, app_registry());
  return uq::run_study(s, uq::RunOptions::quiet());
}

/// Whether building `study` is refused with an issue at the JSON path `path`.
inline bool study_refused_at(const nlohmann::json& study, const std::string& path) {
  try {
    (void)uq::build_study(study, app_registry());
  } catch (const uq::InputError& e) {
    for (const auto& issue : e.issues()) {
      if (issue.path == path) return true;
    }
  }
  return false;
}

/// Value `index` of the results.h5 dataset `path` in the study directory `dir`.
inline double result_value(const std::filesystem::path& dir, const std::string& path, std::size_t index = 0) {
  return uq::Hdf5File(dir / "results.h5", uq::Hdf5File::Mode::read_only).read_doubles(path)[index];
}

}  // namespace rdea::test
