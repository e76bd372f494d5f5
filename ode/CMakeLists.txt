# SUNDIALS behind one RAII layer (solvers.hpp): ARKODE ERKStep and CVODE. Only this folder
# includes SUNDIALS headers.
rdea_add_library(ode
  SOURCES solvers.cpp
  DEPS SUNDIALS::arkode_shared SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
       SUNDIALS::sunmatrixband_shared SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsolband_shared
       SUNDIALS::sunlinsoldense_shared SUNDIALS::sunnonlinsolfixedpoint_shared)
rdea_no_fuzz_coverage(solvers.cpp)
