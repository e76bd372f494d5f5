find_package(Git QUIET)
set(RDEA_GIT_DESCRIBE "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE RDEA_GIT_DESCRIBE
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
configure_file(version.hpp.in ${PROJECT_BINARY_DIR}/generated/rdea_version.hpp @ONLY)

rdea_add_library(uq
  SOURCES
    # core: what a component implements, the registry and the study-kind driver interface
    core/diagnostics.cpp core/params.cpp core/stream.cpp core/model.cpp core/distribution.cpp core/copula.cpp
    core/field.cpp core/registry.cpp core/display_units.cpp core/driver.cpp
    # the library's composition: its components and drivers into a Registry
    register_components.cpp
    # study: loading a study JSON and documenting its sections
    study/study.cpp study/copula_section.cpp study/reference_docs.cpp
    # run: executing samples (runner, workers, MPI, resume check, convergence gate, cost estimate)
    run/runner.cpp run/progress.cpp run/convergence.cpp run/mpi_executor.cpp run/estimate.cpp run/estimate_record.cpp
    run/parallelism.cpp run/resume_check.cpp
    # store: what a run writes (journal, series, results.h5) and how it writes it safely
    store/journal.cpp store/checksum.cpp store/safe_file.cpp store/series_store.cpp store/results.cpp store/hdf5_file.cpp
    # drivers: one per study kind, and the kinds' algorithms in their folders
    drivers/tables.cpp drivers/estimate_report.cpp drivers/plain_driver.cpp drivers/sweep_driver.cpp
    sweep/sweep.cpp
    drivers/multifidelity_driver.cpp drivers/calibration_driver.cpp drivers/bayesian_driver.cpp drivers/reliability_driver.cpp
    calibration/calibration.cpp calibration/calibration_run.cpp calibration/calibration_diagnosis.cpp
    calibration/calibration_envelope.cpp calibration/calibration_pool.cpp
    multifidelity/multifidelity.cpp multifidelity/multifidelity_run.cpp
    bayes/bayesian.cpp bayes/bayesian_run.cpp bayes/bayesian_design.cpp bayes/synthetic_likelihood.cpp
    bayes/emulator.cpp bayes/mcmc.cpp bayes/goodness_of_fit.cpp
    reliability/subset_simulation.cpp reliability/form.cpp reliability/reliability.cpp reliability/reliability_run.cpp
    # the components: distributions and statistics
    distributions/normal_distribution.cpp distributions/uniform_distribution.cpp distributions/lognormal_distribution.cpp
    statistics/descriptive.cpp statistics/moments_statistic.cpp statistics/spread_intervals.cpp statistics/percentiles_statistic.cpp
    statistics/families.cpp statistics/fit_statistic.cpp statistics/sobol_indices_statistic.cpp statistics/morris_design.cpp statistics/design_check.cpp statistics/morris_statistic.cpp
    statistics/relation_statistics.cpp statistics/histogram_statistic.cpp statistics/metamodel_statistic.cpp statistics/rbd_fast.cpp
    statistics/control_variate.cpp statistics/strength_envelope.cpp statistics/multifidelity_estimators.cpp
    # metamodels: polynomial chaos and kriging numerics, shared by the statistics and the Bayesian emulator
    metamodels/polynomial_chaos.cpp metamodels/sparse_chaos.cpp metamodels/gaussian_process.cpp
  DEPS nlohmann_json::nlohmann_json GSL::gsl Eigen3::Eigen NLopt::nlopt_cxx Threads::Threads rdea_hdf5 MPI::MPI_CXX ZLIB::ZLIB)
# The sanitizer presets compile libraries in unity batches (cmake/Warnings.cmake); these files'
# file-local helpers (kNaN, run_batch, estimate, design, ...) share names with others', so each
# is compiled alone there.
set_source_files_properties(reliability/subset_simulation.cpp reliability/form.cpp reliability/reliability.cpp
                            reliability/reliability_run.cpp drivers/reliability_driver.cpp
                            metamodels/polynomial_chaos.cpp metamodels/sparse_chaos.cpp statistics/metamodel_statistic.cpp statistics/rbd_fast.cpp
                            core/copula.cpp study/copula_section.cpp bayes/emulator.cpp
                            TARGET_DIRECTORY rdea_uq PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
