#include "bar/models/dynamic_bar_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "bar/models/dynamic_bar_kernels.hpp"

namespace rdea::bar {

using nlohmann::json;

namespace {

constexpr const char* kFieldKeys[] = {"modulus_field", "strength_field"};

std::optional<std::string> optional_string(const json& p, const char* key) {
  if (p.at(key).is_null()) return std::nullopt;
  return p.at(key).get<std::string>();
}

std::string number(double v) { return uq::describe_value(v); }

// The study's fields must exist, and each one must be used (an unused field is a mistake).
void check_fields(const json& p, const std::string& path, const uq::ResolveContext& study,
                  uq::Diagnostics& diag) {
  for (const char* key : kFieldKeys) {
    if (p.at(key).is_null()) continue;
    const auto name = p.at(key).get<std::string>();
    if (std::find(study.field_names.begin(), study.field_names.end(), name) == study.field_names.end()) {
      diag.error(uq::pointer_append(path, key),
                 "names field '" + name + "', which /fields does not define" +
                     uq::did_you_mean(name, study.field_names) +
                     (study.field_names.empty() ? "" : "; defined: " + uq::join(study.field_names)));
    }
  }
  for (const auto& f : study.field_names) {
    bool used = false;
    for (const char* key : kFieldKeys)
      used = used || (!p.at(key).is_null() && p.at(key).get<std::string>() == f);
    if (!used)
      diag.error("/fields/" + f,
                 "is not used by the model: name it in /model/modulus_field or /model/strength_field");
  }
}

std::vector<uq::OutputSpec> outputs_of(const json& p) {
  std::vector<uq::OutputSpec> kept;
  for (auto& s : DynamicBarModel::info().outputs) {
    if (!p.at("failure").get<bool>() && s.name.rfind("failure_", 0) == 0) continue;
    kept.push_back(s);
  }
  return kept;
}

}  // namespace

uq::ComponentInfo DynamicBarModel::info() {
  uq::ComponentInfo info(uq::Kind::model, "bar.dynamic",
                         "1-D elastic bar of N segments with random-field modulus and strength, pulled at a constant " "strain rate and integrated by CVODE (BDF or Adams) up to the first segment break: effective " "modulus, peak force, failure position.");
  auto& d = info.params;
  // Geometry and material
  d.add("length", uq::ParamType::number).with_unit("m").above(0).with_default(1.0).with_doc("Bar length L.");
  d.add("area", uq::ParamType::number)
      .with_unit("m^2")
      .above(0)
      .with_default(1e-4)
      .with_doc("Cross-section A.");
  d.add("density", uq::ParamType::number)
      .with_unit("kg/m^3")
      .above(0)
      .with_default(2650.0)
      .with_doc("Density ρ.");
  d.add("modulus", uq::ParamType::number)
      .with_unit("Pa")
      .above(0)
      .with_default(3.1e9)
      .with_doc("Young's modulus Ē; segment j has E_j = Ē × modulus_field at its midpoint.");
  d.add("strength", uq::ParamType::number)
      .with_unit("Pa")
      .above(0)
      .with_default(13e6)
      .with_doc("Tensile strength S̄; segment j has S_j = S̄ × strength_field at its midpoint.");
  d.add("modulus_field", uq::ParamType::string)
      .optional()
      .with_doc("Field whose values (positive multipliers) scale the modulus. Absent: uniform E = Ē.");
  d.add("strength_field", uq::ParamType::string)
      .optional()
      .with_doc("Field whose values (positive multipliers) scale the strength. Absent: uniform S = S̄.");
  d.add("viscosity", uq::ParamType::number)
      .with_unit("Pa s")
      .at_least(0)
      .with_default(0.0)
      .with_doc("η of the Kelvin-Voigt segments, σ = E ε + η dε/dt (0: undamped).");
  d.add("segments", uq::ParamType::integer)
      .at_least(2)
      .at_most(1e6)
      .with_default(100)
      .with_doc("Number N of equal segments (N - 1 free nodes, 2(N - 1) unknowns).");
  // Loading and stop
  d.add("strain_rate", uq::ParamType::number)
      .with_unit("1/s")
      .above(0)
      .with_default(1.0)
      .with_doc("Nominal strain rate: the driven end moves at ε̇ L once the ramp is over.");
  d.add("ramp_time", uq::ParamType::number)
      .with_unit("s")
      .at_least(0)
      .with_default(0.0)
      .with_doc("The end velocity rises linearly from 0 over this time (0: a velocity step, which rings).");
  d.add("max_strain", uq::ParamType::number)
      .with_unit("1")
      .above(0)
      .at_most(0.5)
      .with_default(0.01)
      .with_doc("The run ends when the nominal strain u_N / L reaches this, if no segment broke first.");
  d.add("failure", uq::ParamType::boolean)
      .with_default(true)
      .with_doc(
          "Stop at the first segment whose stress reaches its strength (a realization that reaches "
          "max_strain "
          "unbroken fails); off: elastic to max_strain, no failure_* outputs.");
  d.add("output_points", uq::ParamType::integer)
      .at_least(10)
      .at_most(1e6)
      .with_default(200)
      .with_doc("Curve samples at t_k = k t_end / P, k = 0..P (t_end: time to max_strain), up to the break.");
  d.add("modulus_fraction", uq::ParamType::number)
      .with_unit("1")
      .above(0)
      .at_most(1)
      .with_default(0.5)
      .with_doc(
          "effective_modulus fits the curve points before the fixed-end force first exceeds this fraction of "
          "the peak.");
  // Solver
  d.add("method", uq::ParamType::string)
      .one_of({"bdf", "adams"})
      .with_default("bdf")
      .with_doc(
          "CVODE method: bdf (stiff: fine bars; banded Newton) or adams (non-stiff: coarse bars; fixed "
          "point).");
  d.add("rtol", uq::ParamType::number)
      .with_unit("1")
      .above(0)
      .below(1)
      .with_default(1e-6)
      .with_doc("CVODE relative tolerance of the local error per step.");
  d.add("atol", uq::ParamType::number)
      .with_unit("1")
      .above(0)
      .with_default(1e-9)
      .with_doc(
          "Absolute tolerance as a fraction of the scales: displacements of max_strain L, velocities of ε̇ "
          "L.");
  d.add("max_steps", uq::ParamType::integer)
      .at_least(1)
      .at_most(1e12)
      .with_default(10'000'000)
      .with_doc("A realization taking more CVODE steps fails (checked at each output point).");
  d.check([](const json& p, const std::string& path, const uq::ResolveContext& study, uq::Diagnostics& diag) {
    check_fields(p, path, study, diag);
  });
  info.outputs = {
      {"effective_modulus", uq::OutputKind::scalar, "Pa",
       "least-squares slope (with intercept) of fixed-end force vs end displacement, times L/A, "
       "over the curve points before the first above modulus_fraction x peak"},
      {"peak_force", uq::OutputKind::scalar, "N",
       "largest fixed-end force over the curve points (the break included)"},
      {"failure_position", uq::OutputKind::scalar, "m", "midpoint of the segment that broke (with failure)"},
      {"failure_strain", uq::OutputKind::scalar, "1", "nominal strain u_N / L when it broke (with failure)"},
      {"failure_time", uq::OutputKind::scalar, "s", "time when it broke (with failure)"},
      {"time", uq::OutputKind::series, "s",
       "times of the curve points: k t_end / P up to the stop, then the break"},
      {"displacement", uq::OutputKind::series, "m", "end displacement u_N at the curve points"},
      {"force", uq::OutputKind::series, "N", "tension of the first segment: the fixed end's load cell"},
      {"force_loaded", uq::OutputKind::series, "N",
       "tension of the last segment: the driven end (less its node's inertia)"},
  };
  return info;
}

DynamicBarModel::DynamicBarModel(const uq::BuildContext& context) : uq::Model(outputs_of(context.params)) {
  const json& p = context.params;
  length_ = p.at("length").get<double>();
  area_ = p.at("area").get<double>();
  density_ = p.at("density").get<double>();
  modulus_ = p.at("modulus").get<double>();
  strength_ = p.at("strength").get<double>();
  viscosity_ = p.at("viscosity").get<double>();
  modulus_field_ = optional_string(p, "modulus_field");
  strength_field_ = optional_string(p, "strength_field");
  segments_ = p.at("segments").get<std::size_t>();
  strain_rate_ = p.at("strain_rate").get<double>();
  ramp_time_ = p.at("ramp_time").get<double>();
  max_strain_ = p.at("max_strain").get<double>();
  failure_ = p.at("failure").get<bool>();
  output_points_ = p.at("output_points").get<std::size_t>();
  modulus_fraction_ = p.at("modulus_fraction").get<double>();
  method_ = p.at("method").get<std::string>() == "adams" ? ode::Multistep::adams : ode::Multistep::bdf;
  rtol_ = p.at("rtol").get<double>();
  atol_ = p.at("atol").get<double>();
  max_steps_ = p.at("max_steps").get<long>();
  if (modulus_field_ || strength_field_) {
    const double h = length_ / static_cast<double>(segments_);
    points_.reserve(segments_);
    for (std::size_t j = 0; j < segments_; ++j)
      points_.push_back({(static_cast<double>(j) + 0.5) * h, 0.0, 0.0});
  }
}

void DynamicBarModel::evaluate_impl(const uq::SampleInput& input, uq::Outputs& out) const {
  const std::size_t n = segments_;
  const double h = length_ / static_cast<double>(n);
  // Per-segment constants from the fields (multipliers at the midpoints; none: 1).
  const auto multipliers = [&](const std::optional<std::string>& name, const char* what) {
    std::vector<double> m(n, 1.0);
    if (!name) return m;
    const auto v = input.fields->at(*name);
    for (std::size_t j = 0; j < n; ++j) {
      if (!(v[j] > 0.0) || !std::isfinite(v[j])) {
        throw std::runtime_error(std::string(what) + " multiplier of segment " + std::to_string(j) +
                                 " (field '" + *name + "') is " + number(v[j]) +
                                 ": it must be positive and finite (choose a marginal with "
                                 "positive support, e.g. lognormal, or beta with a positive lower bound)");
      }
      m[j] = v[j];
    }
    return m;
  };
  const std::vector<double> e_mult = multipliers(modulus_field_, "modulus");
  const std::vector<double> s_mult = multipliers(strength_field_, "strength");
  Chain chain;
  chain.stiffness.resize(n);
  chain.dashpot.assign(n, viscosity_ * area_ / h);
  chain.inv_mass = 1.0 / (density_ * area_ * h);
  chain.load = {strain_rate_ * length_, ramp_time_};
  std::vector<double> strength_force(n);  // S_j A [N]
  double compliance = 0.0, e_max = 0.0;   // Σ 1/E_j [1/Pa]
  for (std::size_t j = 0; j < n; ++j) {
    const double e = modulus_ * e_mult[j];
    chain.stiffness[j] = e * area_ / h;
    strength_force[j] = strength_ * s_mult[j] * area_;
    compliance += 1.0 / e;
    e_max = std::max(e_max, e);
  }
  const double static_modulus = static_cast<double>(n) / compliance;  // harmonic mean: segments in series
  const double u_end = max_strain_ * length_;
  const double t_end = chain.load.time_to(u_end);
  // Leapfrog is stable for dt ≤ 2/ω_max, ω_max ≤ 2 c_max / h (Gershgorin on the chain): T ω_max / 2 steps.
  const double explicit_steps = t_end * (2.0 * std::sqrt(e_max / density_) / h) / 2.0;

  // CVODE on the 2(N − 1) unknowns; absolute tolerances scaled by the loading (u: u_end, v: v₀).
  const std::size_t dim = 2 * (n - 1);
  ode::MultistepOptions options;
  options.method = method_;
  options.tolerances.relative = rtol_;
  options.tolerances.absolute_each.resize(dim);
  for (std::size_t i = 0; i < dim; i += 2) {
    options.tolerances.absolute_each[i] = atol_ * u_end;
    options.tolerances.absolute_each[i + 1] = atol_ * chain.load.speed;
  }
  options.max_steps = max_steps_;
  const bool damped = viscosity_ > 0.0;
  if (method_ == ode::Multistep::bdf) {
    options.lower_bandwidth = 3;               // v̇ᵢ ← u_{i−1}
    options.upper_bandwidth = damped ? 2 : 1;  // v̇ᵢ ← v_{i+1} (dashpots); u̇ᵢ ← vᵢ
  }
  ode::Rhs rhs;
  if (damped) {
    rhs = [&chain](double t, std::span<const double> y, std::span<double> ydot) {
      bar_rhs<true>(chain, t, y.data(), ydot.data());
    };
  } else {
    rhs = [&chain](double t, std::span<const double> y, std::span<double> ydot) {
      bar_rhs<false>(chain, t, y.data(), ydot.data());
    };
  }
  const std::vector<double> y0(dim, 0.0);
  ode::MultistepSolver solver(std::move(rhs), 0.0, y0, options);
  std::vector<double> tension(n);
  if (failure_) {
    // g_j = T_j − S_j A: zero where segment j's stress reaches its strength (tension positive).
    solver.set_roots(n, [&](double t, std::span<const double> y, std::span<double> g) {
      segment_tensions(chain, t, y.data(), g.data());
      for (std::size_t j = 0; j < n; ++j) g[j] -= strength_force[j];
    });
  }
  if (ramp_time_ > 0.0 && ramp_time_ < t_end)
    solver.set_stop_time(ramp_time_);  // no step across the ramp's kink

  std::vector<double> time, displacement, force, force_loaded;
  const std::size_t capacity = output_points_ + 2;
  for (auto* s : {&time, &displacement, &force, &force_loaded}) s->reserve(capacity);
  const auto record = [&](double t, std::span<const double> y) {
    segment_tensions(chain, t, y.data(), tension.data());
    if (!std::isfinite(tension[0]) || !std::isfinite(tension[n - 1])) {
      throw std::runtime_error("the force became non-finite at t = " + number(t) + " s");
    }
    time.push_back(t);
    displacement.push_back(chain.load.displacement(t));
    force.push_back(tension[0]);
    force_loaded.push_back(tension[n - 1]);
  };
  record(0.0, y0);
  std::optional<std::size_t> broken;
  for (std::size_t k = 1; k <= output_points_ && !broken; ++k) {
    const double t_k =
        k == output_points_ ? t_end : t_end * static_cast<double>(k) / static_cast<double>(output_points_);
    ode::Stop stop = solver.advance(t_k);
    while (!stop.at_root && stop.time < t_k) stop = solver.advance(t_k);  // returned at the ramp's end
    if (solver.stats().steps > max_steps_) {
      throw std::runtime_error("more than max_steps = " + std::to_string(max_steps_) +
                               " CVODE steps by t = " + number(stop.time) + " s of " + number(t_end) + " s");
    }
    record(stop.time, solver.state());
    if (stop.at_root) {
      // Several segments can reach their strength together (a uniform bar): the most loaded one breaks.
      std::size_t pick = static_cast<std::size_t>(stop.roots.front());
      for (int r : stop.roots) {
        const auto j = static_cast<std::size_t>(r);
        if (tension[j] / strength_force[j] > tension[pick] / strength_force[pick]) pick = j;
      }
      broken = pick;
    }
  }
  if (failure_ && !broken) {
    std::size_t worst = 0;
    for (std::size_t j = 1; j < n; ++j) {
      if (tension[j] / strength_force[j] > tension[worst] / strength_force[worst]) worst = j;
    }
    throw std::runtime_error("no segment reached its strength by max_strain = " + number(max_strain_) +
                             " (the most loaded, segment " + std::to_string(worst) + ", was at " +
                             number(tension[worst] / strength_force[worst]) +
                             " of its strength): raise max_strain, or set failure false for an elastic run");
  }

  const double peak = *std::max_element(force.begin(), force.end());
  // E_eff = (L/A) × the least-squares slope (with intercept) of F against u_N over the points k ≥ 0
  // before the first above modulus_fraction × peak. The intercept absorbs the constant viscous
  // stress η ε̇ of a steady pull and the lag of the ramp (docs/theory.md).
  double s_u = 0.0, s_f = 0.0, s_uu = 0.0, s_uf = 0.0;
  std::size_t used = 0;
  for (std::size_t k = 0; k < force.size() && force[k] <= modulus_fraction_ * peak; ++k, ++used) {
    s_u += displacement[k];
    s_f += force[k];
    s_uu += displacement[k] * displacement[k];
    s_uf += displacement[k] * force[k];
  }
  if (used < 3) {
    throw std::runtime_error("only " + std::to_string(used) +
                             " curve points lie below modulus_fraction x peak force: "
                             "raise output_points or modulus_fraction");
  }
  const double m = static_cast<double>(used);
  const double slope = (m * s_uf - s_u * s_f) / (m * s_uu - s_u * s_u);  // [N/m]
  out.set("effective_modulus", slope * length_ / area_);
  out.set("peak_force", peak);
  if (failure_) {
    out.set("failure_position", (static_cast<double>(*broken) + 0.5) * h);
    out.set("failure_strain", displacement.back() / length_);
    out.set("failure_time", time.back());
  }
  out.set_series("time", std::move(time));
  out.set_series("displacement", std::move(displacement));
  out.set_series("force", std::move(force));
  out.set_series("force_loaded", std::move(force_loaded));

  const ode::SolverStats stats = solver.stats();
  out.diagnostic("steps", static_cast<double>(stats.steps));
  out.diagnostic("rhs_evaluations", static_cast<double>(stats.rhs_evaluations));
  out.diagnostic("jacobian_evaluations", static_cast<double>(stats.jacobian_evaluations));
  out.diagnostic("root_evaluations", static_cast<double>(stats.root_evaluations));
  out.diagnostic("error_test_failures", static_cast<double>(stats.error_test_failures));
  out.diagnostic("nonlinear_failures", static_cast<double>(stats.nonlinear_failures));
  out.diagnostic("method", method_ == ode::Multistep::bdf ? 0.0 : 1.0);  // 0 bdf, 1 adams
  out.diagnostic("explicit_steps_estimate", explicit_steps);
  out.diagnostic("static_modulus", static_modulus);
  out.diagnostic("modulus_fit_points", static_cast<double>(used));
}

}  // namespace rdea::bar
