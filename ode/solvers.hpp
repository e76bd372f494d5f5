#pragma once
/// A thin RAII layer over SUNDIALS (Debian's libsundials-dev 6.4): ARKODE's explicit Runge–Kutta
/// stepper and CVODE's BDF / Adams multistep methods for y' = f(t, y). SUNDIALS' C types stay in
/// solvers.cpp; callers see std::span, std::function and exceptions. An exception thrown by a
/// callback stops the solver and is rethrown from the call that was integrating.
/// docs/theory.md ("Error-controlled integration") says how the tolerances are meant.

#include <cstddef>
#include <functional>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace rdea::ode {

/// f(t, y) → ẏ. ẏ arrives sized like y; every entry must be written.
using Rhs = std::function<void(double t, std::span<const double> y, std::span<double> ydot)>;
/// g(t, y) → g: the solver stops where an entry of g changes sign (CVODE's root finding).
using RootFunction = std::function<void(double t, std::span<const double> y, std::span<double> g)>;

/// The solver gave up (too much work, error test or convergence failures, a failing callback);
/// the message names the SUNDIALS return flag and the time reached.
class SolverError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Local error control: the weighted RMS norm of the estimated local error, with weights
/// 1 / (relative |y_i| + absolute_i), is kept ≤ 1 on every step.
struct Tolerances {
  double relative = 1e-6;
  double absolute = 1e-12;             ///< one absolute tolerance for every component
  std::vector<double> absolute_each;   ///< per component (overrides `absolute` when not empty)
};

/// Counters of a solver so far.
struct SolverStats {
  long steps = 0;
  long rhs_evaluations = 0;        ///< including those of difference-quotient Jacobians
  long error_test_failures = 0;
  long nonlinear_iterations = 0;   ///< CVODE only
  long nonlinear_failures = 0;     ///< CVODE only
  long jacobian_evaluations = 0;   ///< CVODE with Newton only
  long root_evaluations = 0;       ///< CVODE with roots only
  double last_step = 0.0;          ///< size of the last step taken [time units]
  int last_order = 0;              ///< CVODE: order of the last step
};

/// ARKODE ERKStep's Butcher tables worth choosing (order of the method, of its embedding).
enum class ExplicitTable {
  heun_euler_2_1,      ///< 2nd order, for order tests
  bogacki_shampine_3_2,
  zonneveld_4_3,
  dormand_prince_5_4,
  verner_6_5,          ///< the default: 8 stages, efficient at tight tolerances
  fehlberg_8_7,        ///< 13 stages, for very tight tolerances
};

struct ExplicitOptions {
  ExplicitTable table = ExplicitTable::verner_6_5;
  Tolerances tolerances;
  long max_steps = 1'000'000;   ///< per advance() call
  double max_step = 0.0;        ///< 0: unlimited
  double initial_step = 0.0;    ///< 0: ARKODE's estimate
  /// > 0: no error control, every step this long (and shorter to land on t_out) — for checking
  /// a table's order, not for production.
  double fixed_step = 0.0;
};

/// Adaptive explicit Runge–Kutta (ARKODE ERKStep) for non-stiff problems.
class ExplicitRungeKutta {
 public:
  ExplicitRungeKutta(Rhs rhs, double t0, std::span<const double> y0, const ExplicitOptions& options = {});
  ~ExplicitRungeKutta();
  ExplicitRungeKutta(const ExplicitRungeKutta&) = delete;
  ExplicitRungeKutta& operator=(const ExplicitRungeKutta&) = delete;

  /// Integrates to exactly t_out (steps end on it; no interpolation) and returns the state there.
  std::span<const double> advance(double t_out);
  [[nodiscard]] std::span<const double> state() const;
  [[nodiscard]] double time() const;
  [[nodiscard]] SolverStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

enum class Multistep {
  bdf,    ///< backward differentiation, orders 1–5, Newton iteration: stiff problems
  adams,  ///< Adams–Moulton, orders 1–12, fixed-point iteration: non-stiff problems
};

struct MultistepOptions {
  Multistep method = Multistep::bdf;
  Tolerances tolerances;
  long max_steps = 100'000;   ///< per advance() call
  double max_step = 0.0;      ///< 0: unlimited
  double initial_step = 0.0;  ///< 0: CVODE's estimate
  /// BDF's Newton iteration solves with a band matrix of these half-bandwidths (a banded
  /// difference-quotient Jacobian: lower + upper + 1 evaluations of f); -1: dense matrix.
  int lower_bandwidth = -1;
  int upper_bandwidth = -1;
  int max_order = 0;          ///< 0: the method's highest (BDF 5, Adams 12)
};

/// Where an advance() ended.
struct Stop {
  double time = 0.0;
  bool at_root = false;       ///< stopped at a root of the root function before t_out
  std::vector<int> roots;     ///< the entries of g that crossed zero there (when at_root)
};

/// CVODE: variable-order, variable-step BDF or Adams with optional root finding.
class MultistepSolver {
 public:
  MultistepSolver(Rhs rhs, double t0, std::span<const double> y0, const MultistepOptions& options = {});
  ~MultistepSolver();
  MultistepSolver(const MultistepSolver&) = delete;
  MultistepSolver& operator=(const MultistepSolver&) = delete;

  /// Stop at the first sign change of any of the `count` entries of g (before advancing).
  void set_roots(std::size_t count, RootFunction g);
  /// Integrates towards t_out; returns at t_out (interpolated from the last step, CVODE's normal
  /// mode) or at a root found before it. The state is then at Stop::time.
  Stop advance(double t_out);
  /// Never step past t_stop (for a load that changes form there).
  void set_stop_time(double t_stop);
  [[nodiscard]] std::span<const double> state() const;
  [[nodiscard]] double time() const;
  [[nodiscard]] SolverStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rdea::ode
