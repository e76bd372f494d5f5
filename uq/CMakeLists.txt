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
    diagnostics.cpp params.cpp stream.cpp model.cpp distribution.cpp copula.cpp copula_section.cpp field.cpp registry.cpp register_components.cpp
    study.cpp journal.cpp checksum.cpp safe_file.cpp series_store.cpp results.cpp runner.cpp progress.cpp hdf5_file.cpp reference_docs.cpp sweep.cpp convergence.cpp mpi_executor.cpp estimate.cpp estimate_record.cpp parallelism.cpp resume_check.cpp
    calibration.cpp calibration_run.cpp calibration_diagnosis.cpp calibration_envelope.cpp calibration_pool.cpp multifidelity.cpp multifidelity_run.cpp display_units.cpp driver.cpp
    bayesian.cpp bayesian_run.cpp bayesian_design.cpp bayes/synthetic_likelihood.cpp
    drivers/tables.cpp drivers/estimate_report.cpp drivers/plain_driver.cpp drivers/sweep_driver.cpp
    drivers/multifidelity_driver.cpp drivers/calibration_driver.cpp drivers/bayesian_driver.cpp drivers/reliability_driver.cpp
    reliability/subset_simulation.cpp reliability/form.cpp reliability/reliability.cpp reliability/reliability_run.cpp
    distributions/normal_distribution.cpp distributions/uniform_distribution.cpp
    distributions/lognormal_distribution.cpp
    statistics/descriptive.cpp statistics/moments_statistic.cpp statistics/spread_intervals.cpp statistics/percentiles_statistic.cpp
    statistics/families.cpp statistics/fit_statistic.cpp statistics/sobol_indices_statistic.cpp statistics/morris_design.cpp statistics/design_check.cpp statistics/morris_statistic.cpp
    statistics/relation_statistics.cpp statistics/histogram_statistic.cpp statistics/polynomial_chaos.cpp statistics/sparse_chaos.cpp statistics/metamodel_statistic.cpp statistics/rbd_fast.cpp
    statistics/control_variate.cpp statistics/strength_envelope.cpp statistics/multifidelity_estimators.cpp
    bayes/gaussian_process.cpp bayes/emulator.cpp bayes/mcmc.cpp bayes/goodness_of_fit.cpp
  DEPS nlohmann_json::nlohmann_json GSL::gsl Eigen3::Eigen NLopt::nlopt_cxx Threads::Threads rdea_hdf5 MPI::MPI_CXX ZLIB::ZLIB)
# The sanitizer presets compile libraries in unity batches (cmake/Warnings.cmake); these files'
# file-local helpers (kNaN, run_batch, estimate, design, ...) share names with others', so each
# is compiled alone there.
set_source_files_properties(reliability/subset_simulation.cpp reliability/form.cpp reliability/reliability.cpp
                            reliability/reliability_run.cpp drivers/reliability_driver.cpp
                            statistics/polynomial_chaos.cpp statistics/sparse_chaos.cpp statistics/metamodel_statistic.cpp statistics/rbd_fast.cpp
                            copula.cpp copula_section.cpp bayes/emulator.cpp
                            TARGET_DIRECTORY rdea_uq PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
