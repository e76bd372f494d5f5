#pragma once

#include <optional>
#include <string>
#include <vector>

#include "ode/solvers.hpp"
#include "uq/core/model.hpp"
#include "uq/core/registry.hpp"

namespace rdea::bar {

/// `bar.dynamic`: a 1-D elastic bar of N equal segments (lumped masses, Kelvin–Voigt segments)
/// pulled at one end at a prescribed strain rate and held at the other. Each segment's Young's
/// modulus and tensile strength are the study's fields at its midpoint times `modulus` and
/// `strength`. The equations of motion are integrated by CVODE (BDF with a banded Newton solve,
/// or Adams); the run stops when a segment's stress reaches its strength (root finding) or at
/// `max_strain`. Outputs: effective modulus, peak force, failure position and strain, and the
/// force–displacement curve. The cheap model for trying UQ features and the example to copy
/// (docs/adding-a-model.md); docs/theory.md ("1-D dynamic bar") has every equation.
class DynamicBarModel final : public uq::Model {
 public:
  explicit DynamicBarModel(const uq::BuildContext& context);
  static uq::ComponentInfo info();

  /// Segment midpoints (x, 0, 0) [m]; empty when the model names no field.
  [[nodiscard]] std::span<const uq::Point3> field_points() const override { return points_; }

 protected:
  void evaluate_impl(const uq::SampleInput& input, uq::Outputs& outputs) const override;

 private:
  double length_;     ///< L [m]
  double area_;       ///< A [m²]
  double density_;    ///< ρ [kg/m³]
  double modulus_;    ///< Ē, mean Young's modulus [Pa]
  double strength_;   ///< S̄, mean tensile strength [Pa]
  double viscosity_;  ///< η of the Kelvin–Voigt segments [Pa·s]
  std::optional<std::string> modulus_field_, strength_field_;
  std::size_t segments_;
  double strain_rate_;  ///< ε̇ of the driven end, u_N = ε̇ L t after the ramp [1/s]
  double ramp_time_;    ///< [s]
  double max_strain_;   ///< nominal strain u_N / L at which the run ends [1]
  double modulus_fraction_;
  bool failure_;
  std::size_t output_points_;
  ode::Multistep method_;
  double rtol_, atol_;
  long max_steps_;
  std::vector<uq::Point3> points_;
};

}  // namespace rdea::bar
