// bar.dynamic against the theory of the elastic bar (docs/theory.md "1-D dynamic bar"): the static
// modulus of segments in series, the wave speed √(E/ρ), the weakest-link strength, the solver's
// tolerances and the stiffness that makes BDF the method for fine bars.

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "tests/field_support.hpp"
#include "uq/core/stream.hpp"

namespace {

using nlohmann::json;
namespace uq = rdea::uq;

constexpr double kE = 3.1e9;     // default modulus [Pa]
constexpr double kS = 13e6;      // default strength [Pa]
constexpr double kRho = 2650.0;  // default density [kg/m³]
constexpr double kA = 1e-4;      // default area [m²]
constexpr double kL = 1.0;       // default length [m]

struct BarResult {
  std::map<std::string, double> scalar;
  std::map<std::string, std::vector<double>> series;
  std::map<std::string, double> diag;
};

/// Builds bar.dynamic from `params` through the registry (as a study would) and evaluates one
/// sample whose modulus / strength multipliers are given directly (empty: no field).
BarResult run_bar(json params, const std::vector<double>& modulus = {},
                  const std::vector<double>& strength = {}) {
  params["type"] = "bar.dynamic";
  uq::ResolveContext context;
  uq::FieldValues fields;
  if (!modulus.empty()) {
    params["modulus_field"] = "E";
    context.field_names.push_back("E");
    fields.names.push_back("E");
    fields.values.push_back(modulus);
  }
  if (!strength.empty()) {
    params["strength_field"] = "S";
    context.field_names.push_back("S");
    fields.names.push_back("S");
    fields.values.push_back(strength);
  }
  uq::Diagnostics d;
  const json resolved = rdea::test::registry().resolve(uq::Kind::model, params, "/model", context, d);
  d.throw_if_any();
  const auto model = rdea::test::registry().make_model(resolved, "/model", context);
  uq::SampleInput input;
  input.fields = &fields;
  const uq::Evaluation e = model->evaluate(input);
  REQUIRE_MESSAGE(e.ok, e.error);
  BarResult r;
  const auto scalars = model->scalar_names();
  for (std::size_t k = 0; k < scalars.size(); ++k) r.scalar[scalars[k]] = e.scalars[k];
  const auto series = model->series_names();
  for (std::size_t k = 0; k < series.size(); ++k) r.series[series[k]] = e.series[k];
  for (const auto& [name, value] : e.diagnostics) r.diag[name] = value;
  return r;
}

/// n multipliers uniform in [lo, hi] from a fixed stream.
std::vector<double> uniform_multipliers(std::size_t n, double lo, double hi, std::uint64_t seed) {
  uq::Stream s(seed, 0, uq::StreamPurpose::model);
  std::vector<double> m(n);
  for (double& v : m) v = lo + (hi - lo) * s.uniform();
  return m;
}

double harmonic_mean(const std::vector<double>& e) {
  double c = 0.0;
  for (double v : e) c += 1.0 / v;
  return static_cast<double>(e.size()) / c;
}

}  // namespace

TEST_CASE(
    "bar.dynamic: at a slow loading rate the effective modulus is the static one - the harmonic mean of the "
    "segments") {
  // Segments in series: u_N = Σ h σ/E_j, so E_static = N / Σ 1/E_j. Quasi-static: ω₁ t_end ≈ 3400,
  // with η damping the ramp's ringing; the steady viscous stress η ε̇ shifts the curve without
  // changing its slope (the fit has an intercept), so what remains is the decaying transient.
  const auto e = uniform_multipliers(100, 0.5, 1.5, 7);
  std::vector<double> moduli(e.size());
  for (std::size_t j = 0; j < e.size(); ++j) moduli[j] = kE * e[j];
  const double expected = harmonic_mean(moduli);
  const auto r = run_bar({{"segments", 100},
                          {"strain_rate", 1e-3},
                          {"ramp_time", 0.05},
                          {"viscosity", 1e5},
                          {"failure", false},
                          {"max_strain", 1e-3}},
                         e);
  CAPTURE(r.scalar.at("effective_modulus"));
  CAPTURE(expected);
  CHECK(r.diag.at("static_modulus") == doctest::Approx(expected).epsilon(1e-12));
  CHECK(r.scalar.at("effective_modulus") == doctest::Approx(expected).epsilon(5e-3));
  MESSAGE("effective modulus / harmonic mean - 1 = " << r.scalar.at("effective_modulus") / expected - 1.0);
}

TEST_CASE("bar.dynamic: a velocity step travels at c = sqrt(E/rho) and doubles at the fixed end") {
  // A velocity step v₀ at x = L sends a stress wave ρ c v₀ towards the fixed end (impedance ρcA);
  // it arrives at T = L/c and reflects, so the fixed-end force jumps to 2 ρ c A v₀ and stays
  // there until 3T. The discrete chain's long waves travel at c (h √(k/m) = √(E/ρ)); its front
  // spreads over ~N^(1/3) segments, so the half-height crossing lies within ~1 % of T for N = 500.
  // A wave problem resolved in time is not stiff: Adams (19,500 steps in 3 s at N = 1000, where
  // BDF took 23,600 steps in 7 s).
  const double c = std::sqrt(kE / kRho);
  const double T = kL / c;
  const double v0 = 1.0;  // ε̇ = 1 /s on L = 1 m
  const auto r = run_bar({{"segments", 500},
                          {"strain_rate", 1.0},
                          {"failure", false},
                          {"max_strain", 2.5 * T * v0 / kL},
                          {"output_points", 2500},
                          {"modulus_fraction", 1.0},
                          {"method", "adams"}});
  const auto& t = r.series.at("time");
  const auto& f = r.series.at("force");
  const double plateau = 2.0 * kRho * c * kA * v0;
  std::size_t k = 1;
  while (k < f.size() && f[k] < 0.5 * plateau) ++k;
  REQUIRE(k < f.size());
  const double t_half = t[k - 1] + (t[k] - t[k - 1]) * (0.5 * plateau - f[k - 1]) / (f[k] - f[k - 1]);
  double sum = 0.0, n = 0.0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (t[i] > 1.3 * T && t[i] <= 2.5 * T) {
      sum += f[i];
      n += 1.0;
    }
  }
  MESSAGE("arrival at half height: t/T = " << t_half / T
                                           << ", plateau / 2 rho c A v0 = " << sum / n / plateau);
  CHECK(t_half / T == doctest::Approx(1.0).epsilon(0.02));
  CHECK(sum / n / plateau == doctest::Approx(1.0).epsilon(0.02));
}

TEST_CASE(
    "bar.dynamic: in the quasi-static limit the peak force is the weakest segment's strength times the "
    "area") {
  // Steady pull: no inertia, so every segment carries the same stress σ = E_h ε_N + η ε̇ κ
  // (κ = E_h Σ E_j⁻² / Σ E_j⁻¹, docs/theory.md); the weakest segment breaks first, at F = S_min A and
  // nominal strain (S_min − η ε̇ κ)/E_h.
  const std::size_t n = 100;
  const auto e = uniform_multipliers(n, 0.7, 1.3, 11);
  auto s = uniform_multipliers(n, 0.9, 1.3, 12);
  const std::size_t weakest = 37;
  s[weakest] = 0.8;  // 10 % below the next weakest: no dynamic overshoot can break another one first
  std::vector<double> moduli(n);
  for (std::size_t j = 0; j < n; ++j) moduli[j] = kE * e[j];
  const double eh = harmonic_mean(moduli);
  double inv = 0.0, inv2 = 0.0;
  for (double m : moduli) {
    inv += 1.0 / m;
    inv2 += 1.0 / (m * m);
  }
  const double kappa = eh * inv2 / inv;
  const double eta = 1e5, rate = 1e-2;
  const auto r =
      run_bar({{"segments", n}, {"strain_rate", rate}, {"ramp_time", 0.01}, {"viscosity", eta}}, e, s);
  const double h = kL / static_cast<double>(n);
  const double s_min = 0.8 * kS;
  MESSAGE("peak / (S_min A) - 1 = " << r.scalar.at("peak_force") / (s_min * kA) - 1.0
                                    << ", failure strain / theory - 1 = "
                                    << r.scalar.at("failure_strain") / ((s_min - eta * rate * kappa) / eh) -
                                           1.0);
  CHECK(r.scalar.at("peak_force") == doctest::Approx(s_min * kA).epsilon(1e-4));
  CHECK(r.scalar.at("failure_position") ==
        doctest::Approx((static_cast<double>(weakest) + 0.5) * h).epsilon(1e-12));
  CHECK(r.scalar.at("failure_strain") == doctest::Approx((s_min - eta * rate * kappa) / eh).epsilon(1e-4));
}

TEST_CASE("bar.dynamic: tightening the tolerances moves the answer by less than they promise") {
  // A dynamic case (a velocity step, undamped: the bar rings, the break comes within a few wave
  // transits) with random modulus and strength. Answers at rtol = 1e-4, 1e-5, 1e-6 against
  // rtol = 1e-9. CVODE bounds the local error of each step by rtol (weighted RMS); the outputs'
  // global error collects the steps' errors, so the bound checked is 20 × rtol; the effective
  // modulus (a fit over the whole ringing curve) must also change at least 3× less for each 10×
  // tighter rtol. (peak_force is the strength of the segment at the fixed end here, which the root
  // finding hits whatever the tolerance.)
  const std::size_t n = 50;
  const auto e = uniform_multipliers(n, 0.7, 1.3, 21);
  const auto s = uniform_multipliers(n, 0.8, 1.2, 22);
  const auto answer = [&](double rtol) {
    return run_bar({{"segments", n}, {"strain_rate", 1.0}, {"rtol", rtol}, {"atol", rtol * 1e-3}}, e, s);
  };
  const BarResult ref = answer(1e-9);
  std::map<std::string, double> previous;
  for (double rtol : {1e-4, 1e-5, 1e-6}) {
    const BarResult r = answer(rtol);
    for (const std::string name : {"effective_modulus", "peak_force", "failure_strain"}) {
      const double moved = std::abs(r.scalar.at(name) / ref.scalar.at(name) - 1.0);
      CAPTURE(name);
      CAPTURE(rtol);
      MESSAGE("rtol " << rtol << ": " << name << " moved by " << moved << " = " << moved / rtol << " rtol");
      CHECK(moved <= 20.0 * rtol);
      if (name == "effective_modulus" && previous.count(name) != 0) CHECK(moved < previous[name] / 3.0);
      previous[name] = moved;
    }
    CHECK(r.scalar.at("failure_position") == ref.scalar.at("failure_position"));
  }
}

TEST_CASE("bar.dynamic: a stiff bar of 10^4 segments takes BDF a bounded number of steps - Adams far more") {
  // Explicit (leapfrog) stability needs dt ≤ 2/ω_max with ω_max = 2c_max/h: T ω_max / 2 = 1.4e6
  // steps here. BDF with the banded Newton solve follows the slow quasi-static response once η has
  // damped the ramp's ringing.
  const std::size_t n = 10000;
  const auto e = uniform_multipliers(n, 0.5, 1.5, 31);
  std::vector<double> moduli(n);
  for (std::size_t j = 0; j < n; ++j) moduli[j] = kE * e[j];
  const json stiff = {{"segments", n},    {"strain_rate", 1e-2}, {"ramp_time", 0.01},
                      {"viscosity", 1e5}, {"failure", false},    {"max_strain", 1e-3}};
  const auto r = run_bar(stiff, e);
  const double t_end = 1e-3 / 1e-2 + 0.5 * 0.01;  // max_strain / ε̇ + t_r / 2
  const double explicit_steps =
      t_end * (2.0 * std::sqrt(*std::max_element(moduli.begin(), moduli.end()) / kRho) / (kL / n)) / 2.0;
  CHECK(r.diag.at("explicit_steps_estimate") == doctest::Approx(explicit_steps).epsilon(1e-9));
  MESSAGE("BDF steps " << r.diag.at("steps") << " of an explicit " << explicit_steps
                       << "; E_eff / harmonic mean - 1 = "
                       << r.scalar.at("effective_modulus") / harmonic_mean(moduli) - 1.0);
  CHECK(r.diag.at("steps") < 0.01 * explicit_steps);
  CHECK(r.scalar.at("effective_modulus") == doctest::Approx(harmonic_mean(moduli)).epsilon(5e-3));

  // Adams' fixed-point iteration converges only for steps below ~1/|λ_max|: on 100 segments it
  // needs far more steps than BDF for the same answer.
  json small = stiff;
  small["segments"] = 100;
  small["max_strain"] = 2e-4;
  small["ramp_time"] = 0.005;
  const auto e_small = std::vector<double>(e.begin(), e.begin() + 100);
  const auto bdf = run_bar(small, e_small);
  small["method"] = "adams";
  const auto adams = run_bar(small, e_small);
  MESSAGE("100 segments: BDF " << bdf.diag.at("steps") << " steps, Adams " << adams.diag.at("steps"));
  CHECK(adams.diag.at("method") == 1.0);
  CHECK(adams.diag.at("steps") > 10.0 * bdf.diag.at("steps"));
  CHECK(adams.scalar.at("effective_modulus") ==
        doctest::Approx(bdf.scalar.at("effective_modulus")).epsilon(1e-4));
}

TEST_CASE(
    "bar.dynamic: bad input is rejected with its JSON path - bad fields and unbroken bars fail the sample "
    "with a reason") {
  uq::Diagnostics d;
  uq::ResolveContext context;
  context.field_names = {"E", "unused"};
  rdea::test::registry().resolve(
      uq::Kind::model, {{"type", "bar.dynamic"}, {"modulus_field", "e"}, {"segments", 1}, {"method", "rk4"}},
      "/model", context, d);
  std::map<std::string, std::string> issues;
  for (const auto& i : d.issues()) issues[i.path] += i.message;
  CHECK(issues["/model/segments"].find("must be in [2, 1000000]; got 1") != std::string::npos);
  CHECK(issues["/model/method"].find("bdf, adams") != std::string::npos);
  // Field cross-checks run once the keys pass their own checks: a second study with only the field problems.
  uq::Diagnostics f;
  rdea::test::registry().resolve(uq::Kind::model, {{"type", "bar.dynamic"}, {"modulus_field", "e"}}, "/model",
                                 context, f);
  std::map<std::string, std::string> field_issues;
  for (const auto& i : f.issues()) field_issues[i.path] += i.message;
  CHECK(field_issues["/model/modulus_field"].find("did you mean 'E'") != std::string::npos);
  CHECK(field_issues["/fields/unused"].find("is not used by the model") != std::string::npos);

  // A non-positive modulus multiplier, and a bar that reaches max_strain unbroken, fail the sample.
  context.field_names = {"E"};
  const json params = {
      {"type", "bar.dynamic"}, {"segments", 4}, {"modulus_field", "E"}, {"max_strain", 1e-3}};
  uq::Diagnostics ok;
  const json resolved = rdea::test::registry().resolve(uq::Kind::model, params, "/model", context, ok);
  REQUIRE(ok.empty());
  const auto model = rdea::test::registry().make_model(resolved, "/model", context);
  uq::FieldValues fields{{"E"}, {{1.0, -0.2, 1.0, 1.0}}};
  uq::SampleInput input;
  input.fields = &fields;
  const auto bad = model->evaluate(input);
  CHECK_FALSE(bad.ok);
  CHECK(bad.error.find("modulus multiplier of segment 1 (field 'E') is -0.2") != std::string::npos);
  fields.values[0] = {1.0, 1.0, 1.0, 1.0};
  const auto unbroken = model->evaluate(input);
  CHECK_FALSE(unbroken.ok);
  CHECK(unbroken.error.find("no segment reached its strength by max_strain = 0.001") != std::string::npos);
}
