#include "dem/bonds.hpp"
#include "uq/core/diagnostics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace rdea::dem {

namespace {

std::string pair_name(std::uint32_t a, std::uint32_t b) {
  return "bond (" + std::to_string(a) + ", " + std::to_string(b) + ")";
}

std::vector<BondPack> pack_bonds(const std::vector<BondConstants>& constants, const std::vector<double>& radii) {
  const std::size_t m = constants.size();
  std::vector<BondPack> packs((m + kBondPack - 1) / kBondPack);
  for (std::size_t p = 0; p < packs.size(); ++p) {
    BondPack& b = packs[p];
    for (std::size_t w = 0; w < kBondPack; ++w) {
      const std::size_t k = std::min(p * kBondPack + w, m - 1);  // the tail repeats the last bond
      const BondConstants& c = constants[k];
      b.i[w] = c.i;
      b.j[w] = c.j;
      b.rest[w] = c.rest;
      b.kn[w] = c.kn;
      b.radius[w] = radii[k];
      b.kn_per_strength[w] = c.kn * c.inv_fs_max;  // k_n/(A c)
      b.ref_x[w] = c.ref.x();
      b.ref_y[w] = c.ref.y();
      b.ref_z[w] = c.ref.z();
    }
  }
  return packs;
}

}  // namespace

RestLength parse_rest_length(const std::string& name) {
  if (name == "initial") return RestLength::initial;
  if (name == "sum_radii") return RestLength::sum_radii;
  throw std::invalid_argument("unknown rest length rule '" + name + "'; accepted: initial, sum_radii");
}

BondRadius parse_bond_radius(const std::string& name) {
  if (name == "half_distance") return BondRadius::half_distance;
  if (name == "mean_radius") return BondRadius::mean_radius;
  if (name == "min_radius") return BondRadius::min_radius;
  throw std::invalid_argument("unknown bond radius rule '" + name +
                              "'; accepted: half_distance, mean_radius, min_radius");
}

PairRule parse_pair_rule(const std::string& name) {
  if (name == "mean") return PairRule::mean;
  if (name == "harmonic") return PairRule::harmonic;
  if (name == "geometric") return PairRule::geometric;
  if (name == "min") return PairRule::min;
  throw std::invalid_argument("unknown pair rule '" + name + "'; accepted: mean, harmonic, geometric, min");
}

double combine(PairRule rule, double a, double b) {
  switch (rule) {
    case PairRule::mean: return 0.5 * (a + b);
    case PairRule::harmonic: return 2.0 * a * b / (a + b);
    case PairRule::geometric: return std::sqrt(a * b);
    case PairRule::min: return std::min(a, b);
  }
  return 0.5 * (a + b);
}

bool BondSet::bonded(std::uint32_t a, std::uint32_t b) const {
  for (std::uint32_t e = end_start[a]; e < end_start[a + 1]; ++e) {
    if (end_partner[e] == b && broken[end_bond[e] >> 1U] == 0U) return true;
  }
  return false;
}

BondSet make_bonds(const Particles& particles, const std::vector<std::array<std::uint32_t, 2>>& pairs,
                   const BondOptions& options) {
  if (!(options.poisson > -1.0 && options.poisson < 0.5)) {
    throw std::invalid_argument("bond Poisson ratio must be in (-1, 0.5); got " + uq::format_g(options.poisson));
  }
  if (!(options.tan_phi > 0.0) || !std::isfinite(options.tan_phi)) {
    throw std::invalid_argument("bond tan(phi) must be finite and > 0; got " + uq::format_g(options.tan_phi));
  }
  if (!(options.radius_multiplier > 0.0)) {
    throw std::invalid_argument("bond radius multiplier must be > 0");
  }
  if (!(options.bending_factor > 0.0)) {
    throw std::invalid_argument("bond bending factor must be > 0");
  }
  const bool flat = options.model == BondModel::flat_joint;
  FlatJoints fj;
  if (flat) {
    fj.layout = flat_joint_layout(options.flat_joint.radial, options.flat_joint.angular);
    const double phi_b = options.flat_joint.friction_angle_deg;
    const double slit = options.flat_joint.slit_fraction;
    if (!(slit >= 0.0 && slit < 1.0)) {
      throw std::invalid_argument("flat-joint slit fraction must be in [0, 1); got " + uq::format_g(slit));
    }
    const double gapped = options.flat_joint.gapped_fraction;
    if (!(gapped >= 0.0 && slit + gapped < 1.0)) {
      throw std::invalid_argument("flat-joint gapped fraction must be >= 0 with slit + gapped < 1; got " +
                                  uq::format_g(gapped) + " beside slit " + uq::format_g(slit));
    }
    if (gapped > 0.0 && !(options.flat_joint.gap_ratio > 0.0 && std::isfinite(options.flat_joint.gap_ratio))) {
      throw std::invalid_argument("flat-joint gap ratio must be finite and > 0 for gapped joints; got " +
                                  uq::format_g(options.flat_joint.gap_ratio));
    }
    if (!(phi_b >= 0.0 && phi_b < 90.0)) {
      throw std::invalid_argument("flat-joint friction angle must be in [0, 90) degrees; got " + uq::format_g(phi_b));
    }
    if (!(options.flat_joint.radius_multiplier > 0.0) || !std::isfinite(options.flat_joint.radius_multiplier)) {
      throw std::invalid_argument("flat-joint radius multiplier must be finite and > 0");
    }
    fj.tan_phi_b = std::tan(phi_b * std::numbers::pi / 180.0);
  }
  const std::size_t n = particles.size();
  std::vector<std::array<std::uint32_t, 2>> sorted;
  sorted.reserve(pairs.size());
  for (auto [a, b] : pairs) {
    if (a >= n || b >= n) {
      throw std::invalid_argument(pair_name(a, b) + " refers to a particle outside 0.." + std::to_string(n - 1));
    }
    if (a == b) throw std::invalid_argument(pair_name(a, b) + " joins a particle to itself");
    sorted.push_back({std::min(a, b), std::max(a, b)});
  }
  std::sort(sorted.begin(), sorted.end());
  if (auto dup = std::adjacent_find(sorted.begin(), sorted.end()); dup != sorted.end()) {
    throw std::invalid_argument(pair_name((*dup)[0], (*dup)[1]) + " is listed twice");
  }

  BondSet set;
  set.constants.reserve(sorted.size());
  std::vector<double> radii;  // R̄ per bond, for the packs (BondConstants holds only its products)
  radii.reserve(sorted.size());
  const double pi = std::numbers::pi;
  for (auto [i, j] : sorted) {
    const Vec3 d = particles.x[j] - particles.x[i];
    const double L = d.norm();
    if (!(L > 0.0) || !std::isfinite(L)) {
      throw std::invalid_argument(pair_name(i, j) + ": the particles' centres coincide or are not finite");
    }
    const double ri = particles.radius[i];
    const double rj = particles.radius[j];
    double R = 0.5 * L;
    if (options.radius == BondRadius::mean_radius) R = 0.5 * (ri + rj);
    if (options.radius == BondRadius::min_radius) R = std::min(ri, rj);
    R *= options.radius_multiplier;
    const double E = combine(options.stiffness_rule, particles.young[i], particles.young[j]);
    const double c = combine(options.strength_rule, particles.bond_strength[i], particles.bond_strength[j]);
    if (!(E > 0.0) || !std::isfinite(E)) {
      throw std::invalid_argument(pair_name(i, j) + ": Young's modulus " + uq::format_g(E) + " must be finite and > 0");
    }
    if (!(c > 0.0) || !std::isfinite(c)) {
      throw std::invalid_argument(pair_name(i, j) + ": bond strength " + uq::format_g(c) +
                                  " Pa must be finite and > 0 (leave the pair unbonded instead)");
    }
    const double G = E / (2.0 * (1.0 + options.poisson));
    const double A = pi * R * R;
    const double I = 0.25 * pi * R * R * R * R;
    const double J = 2.0 * I;
    BondConstants b{};
    b.i = i;
    b.j = j;
    b.rest = options.rest_length == RestLength::initial ? L : ri + rj;
    b.kn = E * A / L;
    b.ks = G * A / L;
    b.kb = options.bending_factor * E * I / L;
    b.kt = G * J / L;
    b.inv_fn_max = options.tan_phi / (A * c);
    b.inv_fs_max = 1.0 / (A * c);
    b.inv_mb_max = R * options.tan_phi / (I * c);
    b.inv_mt_max = R / (J * c);
    // Reference direction in the mid frame of the pair as it is now (identity for a fresh packing).
    Quat qm;
    qm.coeffs() = particles.q[i].coeffs().dot(particles.q[j].coeffs()) >= 0.0
                      ? Eigen::Vector4d(particles.q[i].coeffs() + particles.q[j].coeffs())
                      : Eigen::Vector4d(particles.q[i].coeffs() - particles.q[j].coeffs());
    qm.normalize();
    b.ref = qm.conjugate() * (d / L);
    if (flat) {
      // The flat joint's interface (docs/theory.md "Flat joint"): R = λ min(r_i, r_j), k_n = E/L and
      // k_s = G/L per unit area, the element strengths c and c/tanφ; the BondConstants carry the
      // intact interface's stiffnesses for the stable step and its A c for the (unused) packs.
      const double Rf = options.flat_joint.radius_multiplier * std::min(ri, rj);
      const double Af = pi * Rf * Rf;
      const double R4 = Rf * Rf * Rf * Rf;
      FlatJointConstants f{};
      f.kn = E / L;
      f.ks = G / L;
      f.radius = Rf;
      f.cohesion = c;
      f.tensile = c / options.tan_phi;
      f.mu = 0.5 * (particles.friction[i] + particles.friction[j]);
      // The s-axis: the coordinate axis least aligned with ref, made perpendicular to it.
      const Vec3 e = b.ref.cwiseAbs().minCoeff() == std::abs(b.ref.x())   ? Vec3::UnitX()
                     : b.ref.cwiseAbs().minCoeff() == std::abs(b.ref.y()) ? Vec3::UnitY()
                                                                           : Vec3::UnitZ();
      f.s_ref = (e - e.dot(b.ref) * b.ref).normalized();
      fj.constants.push_back(f);
      b.kn = f.kn * Af;
      b.ks = f.ks * Af;
      b.kb = f.kn * R4 * fj.layout.bend;
      b.kt = f.ks * R4 * fj.layout.twist;
      b.inv_fn_max = options.tan_phi / (Af * c);
      b.inv_fs_max = 1.0 / (Af * c);
      b.inv_mb_max = options.tan_phi / (0.25 * pi * Rf * Rf * Rf * c);
      b.inv_mt_max = 1.0 / (0.5 * pi * Rf * Rf * Rf * c);
      R = Rf;
    }
    set.constants.push_back(b);
    radii.push_back(R);
  }
  if (flat) {
    const std::size_t m_fj = fj.constants.size() * fj.elements();
    fj.state.assign(m_fj, static_cast<std::uint8_t>(ElementState::bonded));
    fj.slip.assign(2 * m_fj, 0.0);
    fj.broken_elements.assign(fj.constants.size(), 0);
    const std::size_t N = fj.elements();
    const double phi_s = options.flat_joint.slit_fraction, phi_g = options.flat_joint.gapped_fraction;
    for (std::size_t k = 0; k < fj.constants.size(); ++k) {
      const bool slit = slit_joint(set.constants[k].i, set.constants[k].j, phi_s, options.flat_joint.slit_seed);
      // Gapped: the next φ_G of the same draw, so the slit joints do not move with φ_G.
      const bool gapped = !slit && phi_g > 0.0 &&
                          joint_draw(set.constants[k].i, set.constants[k].j, options.flat_joint.slit_seed) < phi_s + phi_g;
      if (!slit && !gapped) continue;
      // Both never bonded: their elements are 'slit' (not cracks; the joint stays while open).
      std::fill_n(fj.state.begin() + static_cast<std::ptrdiff_t>(k * N), N, static_cast<std::uint8_t>(ElementState::slit));
      fj.broken_elements[k] = static_cast<std::uint16_t>(N);
      if (gapped) {
        fj.constants[k].gap0 = options.flat_joint.gap_ratio * fj.constants[k].radius;
        ++fj.gapped_joints;
      } else {
        ++fj.slit_joints;
      }
    }
    set.fj = std::move(fj);
    set.model = BondModel::flat_joint;
  }
  const std::size_t m = set.constants.size();
  set.law = {1.0 / (2.0 * (1.0 + options.poisson)), 0.25 * options.bending_factor, options.tan_phi};
  set.packs = pack_bonds(set.constants, radii);
  set.broken.assign(m, 0);
  // Particle → bond ends, in ascending bond order (counting sort).
  set.end_start.assign(n + 1, 0);
  for (const BondConstants& b : set.constants) {
    ++set.end_start[b.i + 1];
    ++set.end_start[b.j + 1];
  }
  for (std::size_t p = 0; p < n; ++p) set.end_start[p + 1] += set.end_start[p];
  set.end_bond.resize(2 * m);
  set.end_partner.resize(2 * m);
  std::vector<std::uint32_t> fill(set.end_start.begin(), set.end_start.end() - 1);
  for (std::uint32_t k = 0; k < m; ++k) {
    const std::uint32_t i = set.constants[k].i, j = set.constants[k].j;
    set.end_partner[fill[i]] = j;
    set.end_bond[fill[i]++] = 2 * k;
    set.end_partner[fill[j]] = i;
    set.end_bond[fill[j]++] = 2 * k + 1;
  }
  return set;
}

}  // namespace rdea::dem
