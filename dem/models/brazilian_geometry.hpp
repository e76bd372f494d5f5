#pragma once
/// The disc of the Brazilian test and the elastic solution it is checked against: a disc cut
/// from a box packing, turned so that its axis lies along y and the platens (normal to z) load
/// it across a diameter; Hondros' stress along the loaded diameter for a load spread over an arc.
/// docs/theory.md ("Brazilian test").

#include <cstddef>

#include "dem/packing.hpp"
#include "dem/types.hpp"

namespace rdea::dem {

/// The box aspect (thickness / width) to generate so that the disc cut from it with its rim
/// trim × r_max inside the box's side walls has thickness / diameter `ratio`, for `particles`
/// spheres with radii uniform in [r_min, r_max] at `porosity` (their expected volume: the drawn
/// radii make the box ±1 % different). Throws std::invalid_argument naming /model/particles when
/// the trim leaves no disc.
double disc_box_aspect(std::size_t particles, double r_min, double r_max, double porosity, double ratio, double trim);

/// The disc cut from `box_packing`: the spheres lying wholly within the circle of diameter
/// min(box width x, y) − 2 trim × r_max about the box's axis (z), with the bonds among them,
/// turned by 90° about x so the axis is y and the box's z faces become the disc's faces. Throws
/// std::runtime_error naming /model/rim_trim when fewer than 2 spheres or no bonds remain.
Packing cut_disc(const Packing& box_packing, double trim);

/// Hondros' hoop stress σ_θ along the loaded diameter at r = ρR (0 ≤ ρ < 1) of a disc loaded by
/// a total force P spread as a uniform pressure over arcs 2α at both ends, in units of
/// 2P/(πDt), tension positive: 1 at the centre as α → 0, (sin 2α − α)/α at any α.
double hondros_hoop(double rho, double alpha);
/// The mean of hondros_hoop over |ρ| ≤ b (Simpson's rule, 400 intervals) [-].
double hondros_band_mean(double b, double alpha);

}  // namespace rdea::dem
