#include "dem/flat_joint_packs.hpp"

#include <algorithm>
#include <cmath>

namespace rdea::dem {

FlatJointPacks pack_flat_joints(const BondSet& bonds) {
  FlatJointPacks out;
  const FlatJoints& fj = bonds.fj;
  const FlatJointLayout& L = fj.layout;
  const std::size_t m = bonds.size();
  if (m == 0 || bonds.model != BondModel::flat_joint) return out;
  // The layout's sums (unit R): Σa and B = ½ Σ a (s² + t²) (layout.twist = 2B); ρ the farthest centroid.
  double sum_a = 0.0, rho = 0.0;
  for (std::size_t e = 0; e < L.size(); ++e) {
    sum_a += L.area[e];
    rho = std::max(rho, std::sqrt(L.s[e] * L.s[e] + L.t[e] * L.t[e]));
  }
  const double B = 0.5 * L.twist;
  out.law = {bonds.law.shear_ratio, B / sum_a, bonds.law.shear_ratio * 2.0 * B / sum_a, rho, fj.tan_phi_b};
  out.bond.resize(m);
  for (std::size_t k = 0; k < m; ++k) out.bond[k] = static_cast<std::uint32_t>(k);
  out.geometry.resize((m + kBondPack - 1) / kBondPack);
  out.strength.resize(out.geometry.size());
  for (std::size_t p = 0; p < out.geometry.size(); ++p) {
    BondPack& g = out.geometry[p];
    FlatJointStrengthPack& s = out.strength[p];
    for (std::size_t w = 0; w < kBondPack; ++w) {
      const std::size_t k = std::min(p * kBondPack + w, m - 1);  // the tail repeats the last joint
      const BondConstants& c = bonds.constants[k];
      const FlatJointConstants& f = fj.constants[k];
      g.i[w] = c.i;
      g.j[w] = c.j;
      g.rest[w] = c.rest;
      g.kn[w] = f.kn * f.radius * f.radius * sum_a;  // K_n = k_n R² Σa
      g.radius[w] = f.radius;
      g.kn_per_strength[w] = 0.0;
      g.ref_x[w] = c.ref.x();
      g.ref_y[w] = c.ref.y();
      g.ref_z[w] = c.ref.z();
      s.tensile_gap[w] = f.tensile / f.kn;
      s.cohesion_gap[w] = f.cohesion / f.kn;
    }
  }
  return out;
}

static_assert(sizeof(FlatJointStrengthPack) == 2 * kBondPack * sizeof(double),
              "move_flat_joint_slot copies every field of FlatJointStrengthPack");
void move_flat_joint_slot(FlatJointPacks& packs, std::size_t from, std::size_t to) {
  const std::size_t pf = from / kBondPack, lf = from % kBondPack, pt = to / kBondPack, lt = to % kBondPack;
  copy_bond_lane(packs.geometry[pf], lf, packs.geometry[pt], lt);
  packs.strength[pt].tensile_gap[lt] = packs.strength[pf].tensile_gap[lf];
  packs.strength[pt].cohesion_gap[lt] = packs.strength[pf].cohesion_gap[lf];
  if (to < packs.bond.size()) packs.bond[to] = packs.bond[from];
}

}  // namespace rdea::dem
