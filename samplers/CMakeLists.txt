rdea_add_library(samplers
  SOURCES monte_carlo_sampler.cpp latin_hypercube_sampler.cpp sobol_sampler.cpp saltelli_sampler.cpp morris_sampler.cpp design_sampler.cpp
          register_components.cpp
  DEPS rdea::uq GSL::gsl)
