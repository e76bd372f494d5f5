#pragma once
/// The bar's equations of motion on flat arrays (docs/theory.md "1-D dynamic bar (bar.dynamic)").
/// N segments join N + 1 nodes; node 0 is fixed, node N is driven; the N − 1 free nodes carry the
/// state, interleaved y = (u₁, v₁, u₂, v₂, …), so ∂ẏ/∂y is banded: the row of v̇ᵢ reaches
/// u_{i−1} (3 to the left) and v_{i+1} (2 to the right), the row of u̇ᵢ only vᵢ (1 to the right).

#include <cmath>
#include <cstddef>
#include <vector>

namespace rdea::bar {

/// Prescribed displacement of the driven end: its velocity rises linearly from 0 to `speed`
/// over `ramp_time` (0: a velocity step at t = 0) and then stays there.
struct EndLoading {
  double speed = 0.0;      ///< v₀ = ε̇ L [m/s]
  double ramp_time = 0.0;  ///< t_r [s]

  /// u_N(t) [m]: v₀ t²/(2 t_r) during the ramp, v₀ (t − t_r/2) after it.
  [[nodiscard]] double displacement(double t) const {
    return t < ramp_time ? 0.5 * speed * t * t / ramp_time : speed * (t - 0.5 * ramp_time);
  }
  /// v_N(t) [m/s].
  [[nodiscard]] double velocity(double t) const { return t < ramp_time ? speed * t / ramp_time : speed; }
  /// The time at which u_N reaches u ≥ 0 [s] (the inverse of displacement()).
  [[nodiscard]] double time_to(double u) const {
    if (u < 0.5 * speed * ramp_time) return std::sqrt(2.0 * u * ramp_time / speed);
    return u / speed + 0.5 * ramp_time;
  }
};

/// Per-segment constants of one realization, derived once from its fields.
struct Chain {
  std::vector<double> stiffness;  ///< k_j = E_j A / h of segment j [N/m]
  std::vector<double> dashpot;    ///< c_j = η A / h [N·s/m] (Kelvin–Voigt); all 0 without damping
  double inv_mass = 0.0;          ///< 1 / (ρ A h), the same for every free node [1/kg]
  EndLoading load;

  [[nodiscard]] std::size_t segments() const { return stiffness.size(); }
};

/// Tension T_j = k_j (u_{j+1} − u_j) + c_j (v_{j+1} − v_j) [N] of every segment j into `tension`
/// (size N), with node 0 at rest and node N at the prescribed u_N(t), v_N(t).
inline void segment_tensions(const Chain& c, double t, const double* y, double* tension) {
  const std::size_t n = c.segments();
  const double* k = c.stiffness.data();
  const double* d = c.dashpot.data();
  tension[0] = k[0] * y[0] + d[0] * y[1];
  for (std::size_t j = 1; j + 1 < n; ++j) {
    const double* a = y + 2 * (j - 1);  // u_j, v_j, u_{j+1}, v_{j+1}
    tension[j] = k[j] * (a[2] - a[0]) + d[j] * (a[3] - a[1]);
  }
  const double* last = y + 2 * (n - 2);
  tension[n - 1] = k[n - 1] * (c.load.displacement(t) - last[0]) + d[n - 1] * (c.load.velocity(t) - last[1]);
}

/// ẏ = f(t, y): u̇ᵢ = vᵢ, v̇ᵢ = (T_i − T_{i−1}) / m. One pass over the nodes carrying the tension
/// of the segment on the left: 2 loads of y, 2 of constants and ~8 flops per node, no scratch
/// array (the rhs runs (lower + upper + 1) extra times per banded Jacobian). `Damped` drops the
/// dashpot terms at compile time for the undamped bar.
template <bool Damped>
inline void bar_rhs(const Chain& c, double t, const double* y, double* ydot) {
  const std::size_t n = c.segments();
  const double* k = c.stiffness.data();
  const double* d = c.dashpot.data();
  const double inv_m = c.inv_mass;
  double left = k[0] * y[0] + (Damped ? d[0] * y[1] : 0.0);  // T_0: node 0 is fixed
  for (std::size_t i = 1; i + 1 < n; ++i) {                  // node i; segment i joins nodes i, i + 1
    const double* a = y + 2 * (i - 1);
    const double right = k[i] * (a[2] - a[0]) + (Damped ? d[i] * (a[3] - a[1]) : 0.0);
    ydot[2 * (i - 1)] = a[1];
    ydot[2 * (i - 1) + 1] = (right - left) * inv_m;
    left = right;
  }
  const double* a = y + 2 * (n - 2);  // the last free node, n − 1, tied to the driven node n
  const double right =
      k[n - 1] * (c.load.displacement(t) - a[0]) + (Damped ? d[n - 1] * (c.load.velocity(t) - a[1]) : 0.0);
  ydot[2 * (n - 2)] = a[1];
  ydot[2 * (n - 2) + 1] = (right - left) * inv_m;
}

}  // namespace rdea::bar
