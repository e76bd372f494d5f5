#pragma once
/// Parallel bonds in the ESyS-Particle rotational-bond formulation (Wang et al. 2006; ESyS
/// `BrittleBeamPrms`), with the conventions ESyS leaves questionable made explicit options.
/// docs/theory.md ("Parallel bond") gives every formula and the reason for each default.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "dem/flat_joint.hpp"
#include "dem/particles.hpp"
#include "dem/types.hpp"

namespace rdea::dem {

/// Which length the normal spring is stress-free at.
enum class RestLength {
  initial,    ///< the centre distance when the bond is made (the paper's text: Δu_n from the initial distance)
  sum_radii,  ///< r₁ + r₂, as ESyS's code does (a bond made across a gap starts pre-stressed)
};
/// The bond radius R̄ of the cross-section A = πR̄², I = πR̄⁴/4, J = πR̄⁴/2.
enum class BondRadius {
  half_distance,  ///< L/2 with L the initial centre distance (ESyS `meanR_scaling`, default)
  mean_radius,    ///< (r₁ + r₂)/2
  min_radius,     ///< min(r₁, r₂) (PFC; ESyS with meanR_scaling off)
};
/// How a bond takes a property from its two particles' values a and b.
enum class PairRule {
  mean,       ///< (a + b)/2 — keeps the mean bond property equal to the mean particle property
  harmonic,   ///< 2ab/(a + b) — two half-bonds in series (stiffness)
  geometric,  ///< √(ab)
  min,        ///< min(a, b) — weakest link (strength)
};

RestLength parse_rest_length(const std::string& name);
BondRadius parse_bond_radius(const std::string& name);
PairRule parse_pair_rule(const std::string& name);
double combine(PairRule rule, double a, double b);

struct BondOptions {
  double poisson = 0.25;        ///< Poisson ratio ν of the particles: G = E/(2(1+ν)) [-]
  double tan_phi = 1.0;         ///< tan φ: tensile strength c/tanφ and the moment strengths [-]
  RestLength rest_length = RestLength::initial;
  BondRadius radius = BondRadius::half_distance;
  double radius_multiplier = 1.0;  ///< λ̄: R̄ = λ̄ × the radius rule [-]
  double bending_factor = 0.5;     ///< ESyS applies M_b = ½ k_b θ_b; 1 gives the Euler–Bernoulli beam
  PairRule stiffness_rule = PairRule::mean;  ///< E of the bond from E₁, E₂
  PairRule strength_rule = PairRule::mean;   ///< c of the bond from c₁, c₂
  /// The law: the parallel bond (default) or the flat joint, which takes its interface radius,
  /// elements and φ_b from `flat_joint`, its k_n, k_s per area from E/L and G/L, its element
  /// cohesion c and tensile strength c/tanφ from the particles' c and tan_phi, and the friction of
  /// its broken elements from the particles' μ (docs/theory.md "Flat joint"). The radius rule,
  /// radius multiplier and bending factor are the parallel bond's only (the specimen's contacts
  /// take the first two).
  BondModel model = BondModel::parallel;
  FlatJointOptions flat_joint;
};

/// Per-bond constants, derived once from the particles (one cache line and a half per bond):
/// the scalar kernel's record; the SIMD loop reads the smaller BondPack.
struct BondConstants {
  std::uint32_t i, j;  ///< particle indices, i < j
  double rest;         ///< rest length of the normal spring [m]
  double kn;           ///< normal stiffness E A / L [N/m]
  double ks;           ///< shear stiffness G A / L [N/m]
  double kb;           ///< bending stiffness × bending factor: factor·E I / L [N·m/rad]
  double kt;           ///< twisting stiffness G J / L [N·m/rad]
  double inv_fn_max;   ///< 1/F_n,max, F_n,max = A c / tanφ [1/N]
  double inv_fs_max;   ///< 1/F_s,max, F_s,max = A c [1/N]
  double inv_mb_max;   ///< 1/M_b,max, M_b,max = I c / (R̄ tanφ) [1/(N·m)]
  double inv_mt_max;   ///< 1/M_t,max, M_t,max = J c / R̄ [1/(N·m)]
  Vec3 ref;            ///< bond direction in the pair's mid frame at creation (unit)
};

/// The bond-wide ratios of the force law (BondOptions), with which the SIMD kernel derives k_s,
/// k_b, k_t and the strength bound from k_n, R̄ and k_n/(A c) per bond (BondPack).
struct BondLaw {
  double shear_ratio = 0.4;    ///< G/E = 1/(2(1+ν)): k_s = ratio·k_n, k_t = ratio·k_n R̄²/2
  double bend_quarter = 0.125; ///< bending factor/4: k_b = factor·E I/L = (factor/4) k_n R̄²
  double tan_phi = 1.0;
};

/// Bonds per BondPack: the SIMD block width of the AVX2 kernel and the granule of thread ranges.
inline constexpr std::size_t kBondPack = 8;

/// What the SIMD force loop reads of kBondPack consecutive bonds, one array per quantity (vector
/// loads instead of a gather from BondConstants) and 64 bytes per bond instead of 104: the loop
/// streams every bond's constants each step, so their size is memory traffic. The other
/// constants follow from these and BondLaw (docs/theory.md "Parallel bond"):
/// k_s = (G/E)k_n, k_b = (f_b/4)k_n R̄², k_t = (G/E)k_n R̄²/2, and the criterion's terms are
/// e·tanφ·δ_n, e·(G/E)|δ_s|, e·f_b·tanφ·R̄|θ_b|, e·(G/E)·R̄|θ_t| with e = k_n/(A c) [1/m].
/// Lanes past the last bond repeat it (they are computed and ignored).
struct alignas(64) BondPack {
  std::uint32_t i[kBondPack], j[kBondPack];
  double rest[kBondPack];          ///< [m]
  double kn[kBondPack];            ///< [N/m]
  double radius[kBondPack];        ///< R̄ [m]
  double kn_per_strength[kBondPack];  ///< e = k_n/(A c) = 1/(F_s,max/k_n) [1/m]
  double ref_x[kBondPack], ref_y[kBondPack], ref_z[kBondPack];
};

// Two index arrays and seven double arrays of kBondPack: a field added to BondPack must be added
// to copy_bond_lane.
static_assert(sizeof(BondPack) == kBondPack * (2 * sizeof(std::uint32_t) + 7 * sizeof(double)),
              "copy_bond_lane copies every field of BondPack");
/// Lane a of `from` into lane b of `to` (a compaction moving bonds down their packs).
inline void copy_bond_lane(const BondPack& from, std::size_t a, BondPack& to, std::size_t b) {
  to.i[b] = from.i[a];
  to.j[b] = from.j[a];
  to.rest[b] = from.rest[a];
  to.kn[b] = from.kn[a];
  to.radius[b] = from.radius[a];
  to.kn_per_strength[b] = from.kn_per_strength[a];
  to.ref_x[b] = from.ref_x[a];
  to.ref_y[b] = from.ref_y[a];
  to.ref_z[b] = from.ref_z[a];
}

/// One broken bond, logged when it breaks.
struct BreakEvent {
  double time;                ///< [s]
  std::uint32_t bond;         ///< index into BondSet::constants
  Vec3 position;              ///< bond midpoint (flat joint: the element's centroid) [m]
  /// Parallel bond: F_n/F_n,max (signed), |F_s|/F_s,max, |M_b|/M_b,max, |M_t|/M_t,max. Flat joint
  /// (one event per element): {σ/σ_t, 0, 0, 0} for a tensile break, {0, τ/τ_c, 0, 0} for a shear one.
  std::array<double, 4> terms;
  double energy;              ///< strain energy the bond (flat joint: the element) held [J]
};

/// The bonds of a scene: constants, the SIMD packs, broken flags and the particle → bond-end
/// lists (bonded()).
struct BondSet {
  std::vector<BondConstants> constants;
  /// The same bonds for the SIMD loop, kBondPack per pack (a Simulation takes them: live_bonds.hpp).
  std::vector<BondPack> packs;
  BondLaw law;
  std::vector<std::uint8_t> broken;
  std::size_t n_broken = 0;  ///< bonds broken (deleted), a flat joint installed slit or gapped not among them
  // Bond ends of particle p: end_bond[end_start[p] .. end_start[p+1]), entry = 2·bond + side
  // (side 0: the bond's i, side 1: its j); ascending.
  std::vector<std::uint32_t> end_start, end_bond;
  /// The particle at the other end of each entry of end_bond: bonded() reads 4 bytes per end
  /// instead of a 104-byte record (the neighbour rebuild asks it for every close pair).
  std::vector<std::uint32_t> end_partner;
  BondModel model = BondModel::parallel;
  /// The flat joints' layout, constants and element state (empty for parallel bonds). Their
  /// BondConstants hold the pair, the rest length, the reference direction and the intact
  /// interface's stiffnesses k_n πR², k_s πR², k_n R⁴·bend, k_s R⁴·twist (the stable step's).
  FlatJoints fj;

  [[nodiscard]] std::size_t size() const { return constants.size(); }
  /// True when particles a and b share an intact bond (a bond excludes their contact).
  /// Bonds not broken: constants.size() − n_broken (a slit or gapped flat joint that went counts as not broken).
  [[nodiscard]] std::size_t intact() const { return constants.size() - n_broken; }
  [[nodiscard]] bool bonded(std::uint32_t a, std::uint32_t b) const;
};

/// Builds the bonds of the given pairs from the particles' current state (positions,
/// orientations, E, c), checking every pair (distinct, in range, no duplicates, finite positive
/// properties). Throws std::invalid_argument naming the pair.
BondSet make_bonds(const Particles& particles, const std::vector<std::array<std::uint32_t, 2>>& pairs,
                   const BondOptions& options);

}  // namespace rdea::dem
