#pragma once
/// Whether a lab test failed in its body (docs/theory.md "Failure diagnostics"): the broken bonds'
/// excess in the end zones next to the loading boundaries, before the peak and at the stop; the
/// main fracture (the largest cluster of touching cracks) — its share of the cracks,
/// the orientation and flatness of its best-fit plane, how much of the specimen's section it
/// spans and where along the loading axis it started; and the second-largest fragment. Computed
/// once from the break log when the test ends, on the particles' initial positions.

#include <cstddef>
#include <vector>

#include "dem/bonds.hpp"
#include "dem/break_log.hpp"
#include "dem/types.hpp"
#include "uq/core/model.hpp"

namespace rdea::dem {

/// The end zones reach this share of the specimen's extent along the loading axis from each end
/// (the and the ISRM's reading: failure at the platens is failure within ~ 1/6 of them).
inline constexpr double kEndZone = 0.15;
/// A main fracture spans the specimen when it covers this share of the section's chord along both
/// directions of its plane ...
inline constexpr double kThroughCoverage = 0.8;
/// ... and its centroid lies in the middle half along the loading axis (not an end crushed).
inline constexpr double kThroughMiddle = 0.25;
/// The main fracture's start: the median position of its first this many cracks within 2 r_max
/// of its plane.
inline constexpr std::size_t kStartCracks = 5;

/// The specimen before loading: the particles' centres and radii and its bonds (broken ones
/// included); the loading axis is z.
struct SpecimenShape {
  const std::vector<Vec3>& centres;
  const std::vector<double>& radius;
  const BondSet& bonds;
};

struct MainFracture {
  std::size_t cracks = 0;        ///< cracks in the cluster
  double share = 0.0;            ///< cracks / all cracks [-]
  double dip = 0.0;              ///< angle of its best-fit plane to the plane normal to z [deg]
  double planarity = 0.0;        ///< 1 − λ_min/λ_mid of its cracks' position covariance [-]
  double coverage = 0.0;         ///< min over the plane's two directions of its extent / the section's chord [-]
  bool through = false;          ///< coverage ≥ kThroughCoverage and centroid in the middle half
  double start_offset = 0.0;     ///< median |z − z_mid| / (L/2) of its first kStartCracks cracks near its plane [-]
};

struct FailureReport {
  double end_bond_share = 0.0;     ///< bonds in the end zones / all bonds [-]
  double end_ratio_prepeak = 0.0;  ///< (pre-peak cracks there / pre-peak cracks) / end_bond_share [-]
  double end_ratio_prepeak_worst = 0.0;  ///< the same for each end zone alone, the larger [-]
  double end_ratio_final = 0.0;    ///< end_ratio_prepeak over every crack at the stop [-]
  std::size_t prepeak_cracks = 0;
  MainFracture fracture;
  double second_fragment = 0.0;    ///< particles in the second-largest fragment / all particles [-]
};

/// The report of a test whose break log `log` holds each break at its load measure; the breaks at
/// or before `peak_at` are the pre-peak ones. `log.bond` must name each break's bond.
FailureReport analyse_failure(const SpecimenShape& specimen, const BreakLog& log, double peak_at);

/// Crack clusters: the cluster of each break (the index of its first break). A crack is a disc at
/// its bond's initial midpoint with half the bond's initial length as radius (the crack of a bond's
/// size, Potyondy & Cundall 2004); two cracks join when their centres lie within the sum of their
/// radii — always so when their bonds share a particle.
std::vector<std::size_t> crack_clusters(const std::vector<Vec3>& centres, const BondSet& bonds,
                                        const std::vector<std::uint32_t>& broken_bonds);

/// The outputs every lab test declares and writes from a report.
std::vector<uq::OutputSpec> failure_outputs();
void write_failure(const FailureReport& report, uq::Outputs& out);
/// analyse_failure then write_failure, and the report's counts as diagnostics.
void write_failure_diagnostics(const SpecimenShape& specimen, const BreakLog& log, double peak_at, uq::Outputs& out);

}  // namespace rdea::dem
