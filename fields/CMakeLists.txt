find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(FFTW3 QUIET IMPORTED_TARGET fftw3)
endif()
if(NOT FFTW3_FOUND)
  message(FATAL_ERROR "rdea: dependency 'fftw3' not found. Install it with:\n    apt-get install libfftw3-dev pkg-config\n"
                      "or run scripts/setup.sh, which installs every package rdea needs.")
endif()

rdea_add_library(fields
  SOURCES
    register_components.cpp
    kernels/scale_of_fluctuation.cpp kernels/squared_exponential_kernel.cpp kernels/exponential_kernel.cpp
    kernels/matern_kernel.cpp
    generators/dense_cholesky.cpp generators/grid_interpolation.cpp generators/cholesky_generator.cpp
    generators/mlem_generator.cpp generators/fft_generator.cpp generators/kronecker_generator.cpp
    generators/auto_generator.cpp
    marginals/beta_distribution.cpp marginals/truncated_normal_distribution.cpp marginals/constant_distribution.cpp
    models/probe_model.cpp
    analysis/average_variance.cpp
  DEPS rdea::uq Eigen3::Eigen PkgConfig::FFTW3)
rdea_no_fuzz_coverage(generators/dense_cholesky.cpp generators/grid_interpolation.cpp generators/cholesky_generator.cpp
                      generators/mlem_generator.cpp generators/fft_generator.cpp generators/kronecker_generator.cpp
                      analysis/average_variance.cpp)
