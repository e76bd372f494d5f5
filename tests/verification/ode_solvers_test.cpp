// The SUNDIALS layer (ode/solvers.hpp) against closed-form solutions: a harmonic oscillator for
// ARKODE's explicit tables (error control and order), a stiff scalar problem for CVODE's BDF
// and Adams, root finding, and the errors a caller gets.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "ode/solvers.hpp"

using namespace rdea::ode;

namespace {

// x'' = −ω² x as y = (x, v); x(0) = 1, v(0) = 0 → x = cos ωt.
constexpr double kOmega = 3.0;
void oscillator(double, std::span<const double> y, std::span<double> f) {
  f[0] = y[1];
  f[1] = -kOmega * kOmega * y[0];
}

double oscillator_error(const ExplicitOptions& options, double t_end) {
  const double y0[2] = {1.0, 0.0};
  ExplicitRungeKutta erk(oscillator, 0.0, y0, options);
  const auto y = erk.advance(t_end);
  return std::hypot(y[0] - std::cos(kOmega * t_end), y[1] + kOmega * std::sin(kOmega * t_end));
}

// y' = −λ (y − cos t) − sin t, y(0) = 1 → y = cos t for any λ; stiff for λ ≫ 1.
constexpr double kLambda = 1e5;
void stiff(double t, std::span<const double> y, std::span<double> f) {
  f[0] = -kLambda * (y[0] - std::cos(t)) - std::sin(t);
}

}  // namespace

TEST_CASE("ode: ERK error control keeps the oscillator's global error near the tolerance") {
  // Over 2 periods the global error of an error-per-step controller is a modest multiple of the
  // tolerance; it must shrink with it (here by >= 100x for a 1e4 tighter tolerance).
  ExplicitOptions loose, tight;
  loose.tolerances = {1e-6, 1e-10, {}};
  tight.tolerances = {1e-10, 1e-14, {}};
  const double t_end = 4.0 * std::numbers::pi / kOmega;
  const double e_loose = oscillator_error(loose, t_end);
  const double e_tight = oscillator_error(tight, t_end);
  CHECK(e_loose < 1e-4);
  CHECK(e_tight < 1e-8);
  CHECK(e_tight < e_loose / 100.0);
}

TEST_CASE("ode: ERK tables converge at their stated order with fixed steps") {
  // Halving a fixed step divides the error by 2^p: observed order within 0.3 of p.
  struct Case {
    ExplicitTable table;
    double order;
    double h;
  };
  for (const Case c : {Case{ExplicitTable::heun_euler_2_1, 2.0, 0.01}, Case{ExplicitTable::bogacki_shampine_3_2, 3.0, 0.02},
                       Case{ExplicitTable::zonneveld_4_3, 4.0, 0.04}, Case{ExplicitTable::dormand_prince_5_4, 5.0, 0.05},
                       Case{ExplicitTable::verner_6_5, 6.0, 0.1}, Case{ExplicitTable::fehlberg_8_7, 8.0, 0.2}}) {
    ExplicitOptions o;
    o.table = c.table;
    o.fixed_step = c.h;
    const double e1 = oscillator_error(o, 2.0);
    o.fixed_step = c.h / 2.0;
    const double e2 = oscillator_error(o, 2.0);
    const double observed = std::log2(e1 / e2);
    CAPTURE(c.order);
    CAPTURE(e1);
    CAPTURE(e2);
    CHECK(observed == doctest::Approx(c.order).epsilon(0.3 / c.order));
  }
}

TEST_CASE("ode: ERK lands on t_out exactly and its statistics count the work") {
  ExplicitOptions o;
  const double y0[2] = {1.0, 0.0};
  ExplicitRungeKutta erk(oscillator, 0.0, y0, o);
  erk.advance(0.37);
  CHECK(erk.time() == 0.37);
  erk.advance(1.0);
  CHECK(erk.time() == 1.0);
  const auto s = erk.stats();
  CHECK(s.steps > 0);
  CHECK(s.rhs_evaluations >= 8 * s.steps);  // Verner 6(5): 8 stages + the padding stage (solvers.cpp)
}

TEST_CASE("ode: CVODE BDF solves a stiff problem in few steps where Adams needs many") {
  // Explicit stability needs h < 2/λ: 5e4 steps for t in [0, 1]. BDF follows cos t with steps
  // limited by accuracy only; Adams with fixed-point iteration is held to the stability bound.
  MultistepOptions bdf;
  bdf.tolerances = {1e-8, 1e-10, {}};
  const double y0[1] = {1.0};
  MultistepSolver s(stiff, 0.0, y0, bdf);
  s.advance(1.0);
  CHECK(s.state()[0] == doctest::Approx(std::cos(1.0)).epsilon(1e-6));
  CHECK(s.stats().steps < 500);
  CHECK(s.stats().jacobian_evaluations > 0);

  MultistepOptions adams = bdf;
  adams.method = Multistep::adams;
  adams.max_steps = 1'000'000;
  MultistepSolver a(stiff, 0.0, y0, adams);
  a.advance(1.0);
  CHECK(a.state()[0] == doctest::Approx(std::cos(1.0)).epsilon(1e-6));
  CHECK(a.stats().steps > 20 * s.stats().steps);
}

TEST_CASE("ode: CVODE band Jacobian matches the dense one on a banded system") {
  // Chain of 40 unit masses and springs, fixed ends, interleaved (x_i, v_i): half-bandwidths 3.
  constexpr int n = 40;
  auto chain = [](double, std::span<const double> y, std::span<double> f) {
    for (int i = 0; i < n; ++i) {
      const double left = i > 0 ? y[2 * (i - 1)] : 0.0;
      const double right = i < n - 1 ? y[2 * (i + 1)] : 0.0;
      f[2 * i] = y[2 * i + 1];
      f[2 * i + 1] = left - 2.0 * y[2 * i] + right;
    }
  };
  std::vector<double> y0(2 * n, 0.0);
  for (int i = 0; i < n; ++i) y0[2 * i] = std::sin(std::numbers::pi * (i + 1) / (n + 1));  // first mode
  MultistepOptions banded;
  banded.tolerances = {1e-10, 1e-12, {}};
  banded.lower_bandwidth = 3;
  banded.upper_bandwidth = 3;
  MultistepOptions dense = banded;
  dense.lower_bandwidth = dense.upper_bandwidth = -1;
  MultistepSolver b(chain, 0.0, y0, banded), d(chain, 0.0, y0, dense);
  b.advance(5.0);
  d.advance(5.0);
  // First mode: x_i(t) = x_i(0) cos ωt, ω = 2 sin(π / (2(n + 1))).
  const double omega = 2.0 * std::sin(std::numbers::pi / (2.0 * (n + 1)));
  for (int i = 0; i < n; ++i) {
    CHECK(b.state()[2 * i] == doctest::Approx(y0[2 * i] * std::cos(omega * 5.0)).epsilon(1e-6).scale(1.0));
    CHECK(b.state()[2 * i] == doctest::Approx(d.state()[2 * i]).epsilon(1e-7).scale(1.0));
  }
}

TEST_CASE("ode: CVODE root finding stops where the solution crosses zero") {
  // y = cos t crosses 0 at π/2; a second root function (y − 2) never crosses.
  MultistepOptions o;
  o.tolerances = {1e-10, 1e-12, {}};
  const double y0[1] = {1.0};
  MultistepSolver s(stiff, 0.0, y0, o);
  s.set_roots(2, [](double, std::span<const double> y, std::span<double> g) {
    g[0] = y[0];
    g[1] = y[0] - 2.0;
  });
  const Stop stop = s.advance(3.0);
  REQUIRE(stop.at_root);
  REQUIRE(stop.roots.size() == 1);
  CHECK(stop.roots[0] == 0);
  CHECK(stop.time == doctest::Approx(std::numbers::pi / 2.0).epsilon(1e-8));
  const Stop end = s.advance(3.0);  // past the root, on to t_out
  CHECK_FALSE(end.at_root);
  CHECK(end.time == doctest::Approx(3.0));
}

TEST_CASE("ode: solver failures and callback exceptions reach the caller") {
  const double y0[1] = {1.0};
  MultistepOptions few;
  few.method = Multistep::adams;
  few.max_steps = 10;
  MultistepSolver s(stiff, 0.0, y0, few);
  CHECK_THROWS_WITH_AS(s.advance(1.0), doctest::Contains("CV_TOO_MUCH_WORK"), SolverError);

  auto throwing = [](double t, std::span<const double>, std::span<double> f) {
    if (t > 0.5) throw std::runtime_error("bond 7 went non-finite");
    f[0] = 1.0;
  };
  MultistepSolver c(throwing, 0.0, y0, {});
  CHECK_THROWS_WITH_AS(c.advance(1.0), "bond 7 went non-finite", std::runtime_error);
  ExplicitRungeKutta e(throwing, 0.0, y0, {});
  CHECK_THROWS_WITH_AS(e.advance(1.0), "bond 7 went non-finite", std::runtime_error);

  ExplicitOptions bad;
  bad.tolerances = {0.0, 0.0, {}};
  CHECK_THROWS_AS(ExplicitRungeKutta(oscillator, 0.0, y0, bad), SolverError);
  MultistepOptions wrong_count;
  wrong_count.tolerances.absolute_each = {1e-9, 1e-9};
  CHECK_THROWS_WITH_AS(MultistepSolver(stiff, 0.0, y0, wrong_count), doctest::Contains("2 given for 1"), SolverError);
}
