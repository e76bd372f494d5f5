#pragma once
/// Units in the tables rdea prints: a stress of 1.0183e+07 Pa reads 10.183 MPa, a modulus
/// 1.7318 GPa, a force 12.6 kN. results.h5 and summary.json keep SI units; only the printed
/// tables scale.

#include <string>

namespace rdea::uq {

struct DisplayUnit {
  std::string unit;    ///< the printed unit (e.g. "MPa")
  double scale = 1.0;  ///< printed value = SI value / scale
};

/// The unit to print values of SI unit `unit` in whose largest magnitude is `magnitude`: Pa as
/// kPa, MPa or GPa, N as kN or MN, m as mm or µm, s as ms or µs, so that the largest lies in
/// [1, 1000); any other unit, a zero or a non-finite magnitude as it is.
DisplayUnit display_unit(const std::string& unit, double magnitude);

}  // namespace rdea::uq
