# The bonded DEM engine (docs/theory.md "DEM engine"); the dem.ucs model joins it to uq.
rdea_add_library(dem
  SOURCES particles.cpp bonds.cpp simulation.cpp packing.cpp
  DEPS rdea::uq Eigen3::Eigen OpenMP::OpenMP_CXX)
