#pragma once
/// ParaView files of a DEM state: particles as points with radius and per-particle data, bonds
/// as line cells (VTK XML UnstructuredGrid, ASCII, written atomically).

#include <string>
#include <utility>
#include <vector>

#include "dem/bonds.hpp"
#include "dem/particles.hpp"

namespace rdea::dem {

/// Points at the particle centres with point data radius, alpha and every named array given
/// (one value per particle); use a Glyph filter (sphere, scaled by radius) in ParaView.
void write_particles_vtu(const std::string& path, const Particles& particles,
                         const std::vector<std::pair<std::string, std::vector<double>>>& arrays);

/// The given bonds as line cells between their particles' centres, with cell data `broken`
/// (1 for a broken bond).
void write_bonds_vtu(const std::string& path, const Particles& particles, const BondSet& bonds, bool broken_only);

}  // namespace rdea::dem
