#pragma once
/// A point of a study's standard-normal germ space given explicitly, for the algorithms that move
/// in it (subset simulation, FORM, importance sampling; uq/reliability/). Plain sample b's germ
/// ξ(b) is every normal it draws: Φ⁻¹ of the mc sampler's coordinates for the parameters and each
/// field's own normals. A Germ is the linear combination Σ weight·ξ(base) plus a shift of the
/// parameters' coordinates. The field generators are linear maps of their normals, so the fields
/// of a combination are the combination of the fields — no generator needs to expose its normals,
/// and a germ of thousands of dimensions is stored as a few (base, weight) pairs.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace rdea::uq {

struct GermTerm {
  std::uint64_t base = 0;  ///< the plain sample whose germ ξ(base) enters
  double weight = 0.0;
};

struct Germ {
  std::vector<GermTerm> terms;
  std::vector<double> shift;  ///< added to the parameters' standard-normal coordinates; empty: none
  /// Added to each field's normals, in the order its generator draws them (FieldSet::germ_sizes);
  /// empty: none. FORM and importance sampling move here; subset simulation needs only terms.
  std::vector<std::vector<double>> field_shift;

  /// ξ(base) itself: sample `base` of a plain mc study, bitwise.
  static Germ plain(std::uint64_t base) { return Germ{{{base, 1.0}}, {}, {}}; }
  [[nodiscard]] bool is_plain() const {
    return shift.empty() && field_shift.empty() && terms.size() == 1 && terms[0].weight == 1.0;
  }
};

/// The conditional-sampling move ρ·g + σ·ξ(fresh) (σ = √(1 − ρ²)), which keeps the standard
/// normal distribution invariant whatever ρ.
inline Germ germ_step(const Germ& from, double rho, std::uint64_t fresh) {
  Germ next;
  next.terms.reserve(from.terms.size() + 1);
  for (const GermTerm& t : from.terms) next.terms.push_back({t.base, rho * t.weight});
  next.terms.push_back({fresh, std::sqrt(std::max(0.0, 1.0 - rho * rho))});
  next.shift = from.shift;
  for (double& s : next.shift) s *= rho;
  next.field_shift = from.field_shift;
  for (auto& f : next.field_shift) {
    for (double& s : f) s *= rho;
  }
  return next;
}

}  // namespace rdea::uq
