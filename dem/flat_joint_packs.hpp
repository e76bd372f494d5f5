#pragma once
/// The intact flat joints' constants for the SIMD fast path (flat_joint_block.hpp), kBondPack joints
/// per pack, one array per quantity as the parallel bond's BondPack.
///
/// While every element of a joint is bonded the interface is linear, and the element sums have
/// closed forms (docs/theory.md "Flat joint: the intact joint"): with k_n, k_s per area, Σa = Σ A_e/R²,
/// B = ½ Σ A_e (s_e² + t_e²)/R⁴ (= Σ A_e s_e²/R⁴ = Σ A_e t_e²/R⁴; Σ A_e s_e = Σ A_e t_e = Σ A_e s_e t_e = 0
/// for N_α ≥ 3),
///   F_n = K_n δ_n, F_s = K_s δ_s, M_b = k_n R⁴ B θ_b, M_t = k_s R⁴ 2B θ_t,  K_n = k_n R² Σa, K_s = k_s R² Σa,
/// the parallel bond's law with these four stiffnesses. An element's stresses are bounded by the
/// same measures: g_e ≤ δ_n + ρR|θ_b| and |u_e| ≤ |δ_s| + ρR|θ_t| (ρR the farthest centroid), so
/// a joint whose bounds stay below σ_t and c − σ tanφ_b breaks no element, and needs no element loop.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "dem/bonds.hpp"

namespace rdea::dem {

/// The bond-wide ratios of the intact joint (FlatJointPacks::law).
struct FlatJointLaw {
  double shear_ratio = 0.4;  ///< k_s/k_n = G/E [-]
  double bend_ratio = 0.0;   ///< k_b/(K_n R²) = B/Σa [-]
  double twist_ratio = 0.0;  ///< k_t/(K_n R²) = (G/E)·2B/Σa [-]
  double rho = 1.0;          ///< the farthest element centroid from the centre / R [-]
  double tan_phi_b = 0.0;    ///< tan φ_b [-]
};

/// What the break bound of kBondPack joints reads besides their BondPack.
struct alignas(64) FlatJointStrengthPack {
  double tensile_gap[kBondPack];   ///< σ_t/k_n (k_n per area): the gap at which an element breaks in tension [m]
  double cohesion_gap[kBondPack];  ///< c/k_n: the shear strength at σ = 0 over k_n [m]
};

/// The fast path's constants of a BondSet's flat joints, by slot (kBondPack per pack; lanes past the
/// last slot repeat it), and the joint of each slot. `geometry` holds i, j, rest, ref and, per
/// joint, kn = K_n [N/m] and radius = R [m] (its kn_per_strength is unused: 0). The slots are the
/// joints not yet gone, in ascending joint order (compact): a joint gone from a pack would cost a
/// lane of the block kernel and send its block through the per-lane loop, as a broken parallel bond
/// would (live_bonds.hpp); the order kept, every particle receives its terms in the same order.
struct FlatJointPacks {
  std::vector<BondPack> geometry;
  std::vector<FlatJointStrengthPack> strength;
  std::vector<std::uint32_t> bond;  ///< the joint (index into BondSet::constants) of each slot
  FlatJointLaw law;

  [[nodiscard]] std::size_t size() const { return bond.size(); }
  [[nodiscard]] std::size_t memory_bytes() const {
    return geometry.capacity() * sizeof(BondPack) + strength.capacity() * sizeof(FlatJointStrengthPack) +
           bond.capacity() * sizeof(std::uint32_t);
  }
};

/// The packs of `bonds` (model flat_joint), from their BondConstants (pair, rest, ref), the joints'
/// FlatJointConstants and the layout's sums; poisson as in BondOptions (k_s/k_n = 1/(2(1 + ν))
/// as make_bonds takes it: BondSet::law.shear_ratio). Slot k is joint k.
FlatJointPacks pack_flat_joints(const BondSet& bonds);

/// Slot `from`'s lanes into slot `to` (its joint in `bond` only where `to` is a slot).
void move_flat_joint_slot(FlatJointPacks& packs, std::size_t from, std::size_t to);

/// Drops the slots s with keep(s) false, the others moved down in order (in place, lanes past the
/// last slot repeating it). Returns the slots kept.
template <class Keep>
std::size_t compact_flat_joint_packs(FlatJointPacks& packs, Keep&& keep) {
  std::size_t w = 0;
  for (std::size_t s = 0; s < packs.size(); ++s) {
    if (!keep(s)) continue;
    if (w != s) move_flat_joint_slot(packs, s, w);
    ++w;
  }
  packs.bond.resize(w);
  packs.geometry.resize((w + kBondPack - 1) / kBondPack);
  packs.strength.resize(packs.geometry.size());
  for (std::size_t b = w; w > 0 && b % kBondPack != 0; ++b) move_flat_joint_slot(packs, w - 1, b);
  return w;
}

}  // namespace rdea::dem
