// `mpirun -np K rdea run STUDY`: every rank checks the study (a bad study ends all ranks with the
// message from rank 0), rank 0 runs it with the others as workers (uq/run/mpi_executor.hpp). Plain
// studies (with or without /convergence) and sweeps run this way; other kinds refuse.
#include <algorithm>
#include <cstdio>
#include <optional>

#include "apps/exit_codes.hpp"
#include "apps/cli_support.hpp"
#include "uq/core/driver.hpp"
#include "uq/drivers/plain_driver.hpp"
#include "uq/drivers/sweep_driver.hpp"
#include "uq/run/mpi_executor.hpp"
#include "uq/study/study.hpp"

namespace rdea::app {

namespace {

struct Loaded {
  uq::Study study;
  std::optional<uq::Sweep> sweep;
};

// The study on this rank; a kind that cannot run under MPI is an input error at its section.
Loaded load_for_mpi(const CliArgs& a, const uq::Registry& registry, const uq::StudyOverrides& overrides) {
  Loaded l;
  l.study = uq::load_study(a.study_path, registry, overrides);
  const uq::StudyDriver& driver = registry.driver_for(l.study.resolved);
  std::string section("/");
  section.append(driver.section());
  if (driver.command() != "run") {
    std::string why("runs with `rdea ");
    why.append(driver.command()).append("`, as one process; start it without mpirun");
    throw uq::InputError(section, why);
  }
  if (const std::string why = driver.refuse(uq::CommandLine{"run", false, false, true}); !why.empty()) {
    throw uq::InputError(section, why);
  }
  if (driver.kind() == "sweep") l.sweep = uq::expand_sweep(l.study.resolved, registry, overrides);
  return l;
}

// Ranks ≥ 1: serve the study's samples, or each design point's in turn while rank 0 says to go on.
int serve(Loaded& l, const uq::Registry& registry, uq::MpiSession& mpi) {
  try {
    if (!l.sweep) {
      uq::serve_samples(l.study, mpi);
      return ok;
    }
    for (const auto& point : l.sweep->points) {
      if (!mpi.all(true)) break;
      uq::Study point_study = uq::build_study(point.document, registry);
      uq::serve_samples(point_study, mpi);
    }
    return ok;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rdea (rank %d): error: %s\n", mpi.rank(), e.what());
    return runtime_error;
  }
}

int run_sweep_mpi(const uq::Sweep& sweep, const uq::Registry& registry, const uq::RunOptions& options,
                  uq::MpiSession& mpi) {
  uq::SweepResult swept;
  std::size_t started = 0;
  try {
    swept = uq::run_sweep(sweep, registry, options, [&](uq::Study& point, const uq::RunOptions& o) {
      (void)mpi.all(true);  // the workers build this point's study and serve it
      ++started;
      return uq::run_study_mpi(point, o, mpi);
    });
  } catch (const uq::OutputDirError& e) {
    std::fprintf(stderr, "rdea: %s\n", e.what());
    std::fflush(stderr);
    mpi.abort(bad_input);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rdea: error: %s\n", e.what());
    std::fflush(stderr);
    mpi.abort(runtime_error);
  }
  if (started < sweep.points.size()) (void)mpi.all(false);  // interrupted: release the workers
  std::printf("(MPI: %d ranks, %d evaluating)\n", mpi.size(), std::max(1, mpi.size() - 1));
  uq::print_sweep(swept);
  return swept.interrupted ? interrupted : ok;
}

int run_plain_mpi(uq::Study& study, const uq::RunOptions& options, uq::MpiSession& mpi) {
  uq::RunResult result;
  try {
    result = uq::run_study_mpi(study, options, mpi);
  } catch (const uq::OutputDirError& e) {  // refused before any work was handed out
    std::fprintf(stderr, "rdea: %s\n", e.what());
    return bad_input;
  } catch (const std::exception& e) {  // a rank may be mid-sample: end them all
    std::fprintf(stderr, "rdea: error: %s\n", e.what());
    std::fflush(stderr);
    mpi.abort(runtime_error);
  }
  std::printf("(MPI: %d ranks, %d evaluating)\n", mpi.size(), std::max(1, mpi.size() - 1));
  uq::print_run(result);
  return exit_code_of(uq::outcome_of(result).end);
}

}  // namespace

int run_under_mpi(const CliArgs& a, const uq::Registry& registry, const uq::StudyOverrides& overrides) {
  uq::MpiSession mpi;
  Loaded loaded;
  std::optional<uq::InputError> problem;
  std::string failure;  // any other error while loading (a packing that cannot be cached, ...)
  try {
    loaded = load_for_mpi(a, registry, overrides);
  } catch (const uq::InputError& e) {
    problem = e;
  } catch (const std::exception& e) {
    failure = e.what();
  }
  // Every rank reaches this collective, whatever failed: a rank that left without it hung the rest.
  if (!mpi.all(!problem && failure.empty())) {
    if (!failure.empty()) {
      std::fprintf(stderr, "rdea (rank %d): error: %s\n", mpi.rank(), failure.c_str());
      return runtime_error;
    }
    if (mpi.rank() == 0) {
      if (problem) return report_input_error(*problem, a.study_path);
      std::fprintf(stderr, "rdea: %s: the study could not be loaded on another rank (is the file visible to every node?)\n",
                   a.study_path.c_str());
    }
    return bad_input;
  }
  if (mpi.rank() != 0) return serve(loaded, registry, mpi);
  const uq::RunOptions options = interactive_options(a);
  if (loaded.sweep) return run_sweep_mpi(*loaded.sweep, registry, options, mpi);
  return run_plain_mpi(loaded.study, options, mpi);
}

}  // namespace rdea::app
