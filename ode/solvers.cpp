#include "ode/solvers.hpp"

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <cmath>
#include <cstdlib>
#include <exception>
#include <sstream>

namespace rdea::ode {

namespace {

// SUNDIALS objects, each freed by its own function.
struct Context {
  SUNContext ctx = nullptr;
  Context() {
    if (SUNContext_Create(nullptr, &ctx) != 0) throw SolverError("SUNDIALS: could not create a context");
  }
  ~Context() { SUNContext_Free(&ctx); }
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
};

struct Vector {
  N_Vector v = nullptr;
  Vector(std::size_t n, SUNContext ctx) : v(N_VNew_Serial(static_cast<sunindextype>(n), ctx)) {
    if (!v) throw SolverError("SUNDIALS: could not allocate a vector of " + std::to_string(n));
  }
  ~Vector() { N_VDestroy(v); }
  Vector(const Vector&) = delete;
  Vector& operator=(const Vector&) = delete;
  [[nodiscard]] double* data() const { return N_VGetArrayPointer(v); }
  [[nodiscard]] std::size_t size() const { return static_cast<std::size_t>(N_VGetLength(v)); }
};

std::span<double> view(N_Vector v) {
  return {N_VGetArrayPointer(v), static_cast<std::size_t>(N_VGetLength(v))};
}

void check_tolerances(const Tolerances& t, std::size_t n) {
  if (!(t.relative >= 0.0) || !std::isfinite(t.relative)) throw SolverError("relative tolerance must be finite and >= 0");
  if (t.absolute_each.empty()) {
    if (!(t.absolute >= 0.0) || !std::isfinite(t.absolute)) throw SolverError("absolute tolerance must be finite and >= 0");
    if (t.relative == 0.0 && t.absolute == 0.0) throw SolverError("relative and absolute tolerance are both 0");
  } else {
    if (t.absolute_each.size() != n) {
      throw SolverError("absolute tolerances: " + std::to_string(t.absolute_each.size()) + " given for " + std::to_string(n) +
                        " components");
    }
    for (double a : t.absolute_each) {
      if (!(a >= 0.0) || !std::isfinite(a)) throw SolverError("absolute tolerances must be finite and >= 0");
    }
  }
}

// What both solvers share: the callbacks, the exception a callback threw, the last SUNDIALS message.
struct Callbacks {
  Rhs rhs;
  RootFunction roots;
  std::exception_ptr error;
  std::string message;

  static int call_rhs(double t, N_Vector y, N_Vector ydot, void* data) {
    auto* self = static_cast<Callbacks*>(data);
    try {
      self->rhs(t, view(y), view(ydot));
      return 0;
    } catch (...) {
      self->error = std::current_exception();
      return -1;  // unrecoverable: the solver returns at once
    }
  }
  static int call_roots(double t, N_Vector y, double* g, void* data) {
    auto* self = static_cast<Callbacks*>(data);
    try {
      self->roots(t, view(y), std::span<double>(g, self->root_count));
      return 0;
    } catch (...) {
      self->error = std::current_exception();
      return -1;
    }
  }
  static void keep_message(int, const char* module, const char* function, char* msg, void* data) {
    auto* self = static_cast<Callbacks*>(data);
    self->message = std::string(module) + " " + function + ": " + msg;
  }
  // Rethrows a callback's exception, or turns a failed return flag into a SolverError.
  void fail(const char* what, const std::string& flag_name, double t) {
    if (error) {
      auto e = error;
      error = nullptr;
      std::rethrow_exception(e);
    }
    std::ostringstream m;
    m << what << " failed at t = " << t << " (" << flag_name << ")";
    if (!message.empty()) m << ": " << message;
    throw SolverError(m.str());
  }
  std::size_t root_count = 0;
};

// SUNDIALS' *GetReturnFlagName returns a malloc'ed string the caller frees.
std::string flag_name(char* name) {
  std::string s = name ? name : "unknown flag";
  std::free(name);
  return s;
}

void require(int flag, const char* call) {
  if (flag != 0) throw SolverError(std::string("SUNDIALS: ") + call + " returned " + std::to_string(flag));
}

ARKODE_ERKTableID table_id(ExplicitTable t) {
  switch (t) {
    case ExplicitTable::heun_euler_2_1: return ARKODE_HEUN_EULER_2_1_2;
    case ExplicitTable::bogacki_shampine_3_2: return ARKODE_BOGACKI_SHAMPINE_4_2_3;
    case ExplicitTable::zonneveld_4_3: return ARKODE_ZONNEVELD_5_3_4;
    case ExplicitTable::dormand_prince_5_4: return ARKODE_DORMAND_PRINCE_7_4_5;
    case ExplicitTable::verner_6_5: return ARKODE_VERNER_8_5_6;
    case ExplicitTable::fehlberg_8_7: return ARKODE_FEHLBERG_13_7_8;
  }
  throw SolverError("unknown explicit Runge-Kutta table");
}

// ERKStep of SUNDIALS 6.4.1 (Debian 12) takes the last stage of a table whose last node is
// c_s = 1 as f(t_{n+1}, y_{n+1}) for the next step, right only for FSAL tables (last row of A = b).
// Measured: Verner 6(5) with fixed steps converges at order 3 (tests/verification/ode_solvers_test).
// Such tables get an extra stage at c = 0 with no weight; it is never reused wrongly, and costs
// one evaluation of f per step.
void set_table(void* mem, ExplicitTable table) {
  ARKodeButcherTable b = ARKodeButcherTable_LoadERK(table_id(table));
  if (!b) throw SolverError("ARKODE: could not load the Butcher table");
  const int s = b->stages;
  bool fsal = true;
  for (int j = 0; j < s; ++j) fsal = fsal && b->A[s - 1][j] == b->b[j];
  if (b->c[s - 1] != 1.0 || fsal) {
    const int flag = ERKStepSetTable(mem, b);
    ARKodeButcherTable_Free(b);
    require(flag, "ERKStepSetTable");
    return;
  }
  ARKodeButcherTable padded = ARKodeButcherTable_Alloc(s + 1, b->d != nullptr ? SUNTRUE : SUNFALSE);
  if (!padded) {
    ARKodeButcherTable_Free(b);
    throw SolverError("ARKODE: could not allocate a Butcher table");
  }
  padded->q = b->q;
  padded->p = b->p;
  for (int i = 0; i <= s; ++i) {
    padded->c[i] = i < s ? b->c[i] : 0.0;
    padded->b[i] = i < s ? b->b[i] : 0.0;
    if (b->d) padded->d[i] = i < s ? b->d[i] : 0.0;
    for (int j = 0; j <= s; ++j) padded->A[i][j] = i < s && j < s ? b->A[i][j] : 0.0;
  }
  const int flag = ERKStepSetTable(mem, padded);
  ARKodeButcherTable_Free(padded);
  ARKodeButcherTable_Free(b);
  require(flag, "ERKStepSetTable");
}

}  // namespace

// ---------------------------------------------------------------- ARKODE ERKStep

struct ExplicitRungeKutta::Impl {
  Context context;
  Vector y;
  Vector absolute;  // per-component absolute tolerances (unused when one value is given)
  Callbacks callbacks;
  void* mem = nullptr;
  double t = 0.0;
  long max_steps = 0;

  Impl(Rhs rhs, double t0, std::span<const double> y0, const ExplicitOptions& o)
      : y(y0.size(), context.ctx), absolute(o.tolerances.absolute_each.empty() ? 1 : y0.size(), context.ctx), t(t0) {
    check_tolerances(o.tolerances, y0.size());
    callbacks.rhs = std::move(rhs);
    std::copy(y0.begin(), y0.end(), y.data());
    mem = ERKStepCreate(&Callbacks::call_rhs, t0, y.v, context.ctx);
    if (!mem) throw SolverError("ARKODE: ERKStepCreate failed");
    require(ERKStepSetUserData(mem, &callbacks), "ERKStepSetUserData");
    require(ERKStepSetErrHandlerFn(mem, &Callbacks::keep_message, &callbacks), "ERKStepSetErrHandlerFn");
    set_table(mem, o.table);
    if (o.tolerances.absolute_each.empty()) {
      require(ERKStepSStolerances(mem, o.tolerances.relative, o.tolerances.absolute), "ERKStepSStolerances");
    } else {
      std::copy(o.tolerances.absolute_each.begin(), o.tolerances.absolute_each.end(), absolute.data());
      require(ERKStepSVtolerances(mem, o.tolerances.relative, absolute.v), "ERKStepSVtolerances");
    }
    max_steps = o.max_steps;
    require(ERKStepSetMaxNumSteps(mem, o.max_steps), "ERKStepSetMaxNumSteps");
    if (o.max_step > 0.0) require(ERKStepSetMaxStep(mem, o.max_step), "ERKStepSetMaxStep");
    if (o.initial_step > 0.0) require(ERKStepSetInitStep(mem, o.initial_step), "ERKStepSetInitStep");
    if (o.fixed_step > 0.0) require(ERKStepSetFixedStep(mem, o.fixed_step), "ERKStepSetFixedStep");
  }
  ~Impl() { ERKStepFree(&mem); }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
};

ExplicitRungeKutta::ExplicitRungeKutta(Rhs rhs, double t0, std::span<const double> y0, const ExplicitOptions& options)
    : impl_(std::make_unique<Impl>(std::move(rhs), t0, y0, options)) {}
ExplicitRungeKutta::~ExplicitRungeKutta() = default;

std::span<const double> ExplicitRungeKutta::advance(double t_out) {
  auto& m = *impl_;
  if (t_out == m.t) return state();
  // The stop time makes the last step end on t_out, so the state there is a step's, not an
  // interpolant's (the convergence study compares states at fixed times).
  require(ERKStepSetStopTime(m.mem, t_out), "ERKStepSetStopTime");
  double reached = m.t;
  const int flag = ERKStepEvolve(m.mem, t_out, m.y.v, &reached, ARK_NORMAL);
  m.t = reached;
  if (flag < 0) m.callbacks.fail("ARKODE ERKStep", flag_name(ERKStepGetReturnFlagName(flag)), reached);
  return state();
}

std::span<const double> ExplicitRungeKutta::state() const { return {impl_->y.data(), impl_->y.size()}; }
double ExplicitRungeKutta::time() const { return impl_->t; }

SolverStats ExplicitRungeKutta::stats() const {
  SolverStats s;
  ERKStepGetNumSteps(impl_->mem, &s.steps);
  ERKStepGetNumRhsEvals(impl_->mem, &s.rhs_evaluations);
  ERKStepGetNumErrTestFails(impl_->mem, &s.error_test_failures);
  ERKStepGetLastStep(impl_->mem, &s.last_step);
  return s;
}

// ---------------------------------------------------------------- CVODE

struct MultistepSolver::Impl {
  Context context;
  Vector y;
  Vector absolute;
  Callbacks callbacks;
  void* mem = nullptr;
  SUNMatrix matrix = nullptr;
  SUNLinearSolver linear = nullptr;
  SUNNonlinearSolver nonlinear = nullptr;
  double t = 0.0;
  std::vector<int> root_info;

  Impl(Rhs rhs, double t0, std::span<const double> y0, const MultistepOptions& o)
      : y(y0.size(), context.ctx), absolute(o.tolerances.absolute_each.empty() ? 1 : y0.size(), context.ctx), t(t0) {
    check_tolerances(o.tolerances, y0.size());
    callbacks.rhs = std::move(rhs);
    std::copy(y0.begin(), y0.end(), y.data());
    mem = CVodeCreate(o.method == Multistep::bdf ? CV_BDF : CV_ADAMS, context.ctx);
    if (!mem) throw SolverError("CVODE: CVodeCreate failed");
    try {
      configure(o, y0.size());
    } catch (...) {
      release();
      throw;
    }
  }

  void configure(const MultistepOptions& o, std::size_t n) {
    require(CVodeInit(mem, &Callbacks::call_rhs, t, y.v), "CVodeInit");
    require(CVodeSetUserData(mem, &callbacks), "CVodeSetUserData");
    require(CVodeSetErrHandlerFn(mem, &Callbacks::keep_message, &callbacks), "CVodeSetErrHandlerFn");
    if (o.tolerances.absolute_each.empty()) {
      require(CVodeSStolerances(mem, o.tolerances.relative, o.tolerances.absolute), "CVodeSStolerances");
    } else {
      std::copy(o.tolerances.absolute_each.begin(), o.tolerances.absolute_each.end(), absolute.data());
      require(CVodeSVtolerances(mem, o.tolerances.relative, absolute.v), "CVodeSVtolerances");
    }
    require(CVodeSetMaxNumSteps(mem, o.max_steps), "CVodeSetMaxNumSteps");
    if (o.max_step > 0.0) require(CVodeSetMaxStep(mem, o.max_step), "CVodeSetMaxStep");
    if (o.initial_step > 0.0) require(CVodeSetInitStep(mem, o.initial_step), "CVodeSetInitStep");
    if (o.max_order > 0) require(CVodeSetMaxOrd(mem, o.max_order), "CVodeSetMaxOrd");
    if (o.method == Multistep::adams) {
      // Fixed-point iteration: no Jacobian, converges while h stays within the explicit
      // stability region — which is what makes Adams a non-stiff method here.
      nonlinear = SUNNonlinSol_FixedPoint(y.v, 0, context.ctx);
      if (!nonlinear) throw SolverError("CVODE: could not create the fixed-point solver");
      require(CVodeSetNonlinearSolver(mem, nonlinear), "CVodeSetNonlinearSolver");
      return;
    }
    const auto size = static_cast<sunindextype>(n);
    if (o.lower_bandwidth >= 0 && o.upper_bandwidth >= 0) {
      if (o.lower_bandwidth >= static_cast<int>(n) || o.upper_bandwidth >= static_cast<int>(n)) {
        throw SolverError("band widths " + std::to_string(o.lower_bandwidth) + "/" + std::to_string(o.upper_bandwidth) +
                          " must be below the system size " + std::to_string(n));
      }
      matrix = SUNBandMatrix(size, o.upper_bandwidth, o.lower_bandwidth, context.ctx);
      if (matrix) linear = SUNLinSol_Band(y.v, matrix, context.ctx);
    } else {
      matrix = SUNDenseMatrix(size, size, context.ctx);
      if (matrix) linear = SUNLinSol_Dense(y.v, matrix, context.ctx);
    }
    if (!matrix || !linear) throw SolverError("CVODE: could not create the linear solver for " + std::to_string(n) + " unknowns");
    require(CVodeSetLinearSolver(mem, linear, matrix), "CVodeSetLinearSolver");
  }

  void release() {
    CVodeFree(&mem);
    if (linear) SUNLinSolFree(linear);
    if (matrix) SUNMatDestroy(matrix);
    if (nonlinear) SUNNonlinSolFree(nonlinear);
    linear = nullptr;
    matrix = nullptr;
    nonlinear = nullptr;
  }
  ~Impl() { release(); }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
};

MultistepSolver::MultistepSolver(Rhs rhs, double t0, std::span<const double> y0, const MultistepOptions& options)
    : impl_(std::make_unique<Impl>(std::move(rhs), t0, y0, options)) {}
MultistepSolver::~MultistepSolver() = default;

void MultistepSolver::set_roots(std::size_t count, RootFunction g) {
  auto& m = *impl_;
  m.callbacks.roots = std::move(g);
  m.callbacks.root_count = count;
  m.root_info.assign(count, 0);
  require(CVodeRootInit(m.mem, static_cast<int>(count), count ? &Callbacks::call_roots : nullptr), "CVodeRootInit");
  // A root function that is zero at the start (an unloaded segment at zero strength) is not an error.
  if (count) require(CVodeSetNoInactiveRootWarn(m.mem), "CVodeSetNoInactiveRootWarn");
}

void MultistepSolver::set_stop_time(double t_stop) { require(CVodeSetStopTime(impl_->mem, t_stop), "CVodeSetStopTime"); }

Stop MultistepSolver::advance(double t_out) {
  auto& m = *impl_;
  Stop stop;
  double reached = m.t;
  const int flag = CVode(m.mem, t_out, m.y.v, &reached, CV_NORMAL);
  m.t = reached;
  stop.time = reached;
  if (flag < 0) m.callbacks.fail("CVODE", flag_name(CVodeGetReturnFlagName(flag)), reached);
  if (flag == CV_ROOT_RETURN) {
    stop.at_root = true;
    require(CVodeGetRootInfo(m.mem, m.root_info.data()), "CVodeGetRootInfo");
    for (std::size_t k = 0; k < m.root_info.size(); ++k) {
      if (m.root_info[k] != 0) stop.roots.push_back(static_cast<int>(k));
    }
  }
  return stop;
}

std::span<const double> MultistepSolver::state() const { return {impl_->y.data(), impl_->y.size()}; }
double MultistepSolver::time() const { return impl_->t; }

SolverStats MultistepSolver::stats() const {
  SolverStats s;
  void* mem = impl_->mem;
  CVodeGetNumSteps(mem, &s.steps);
  long rhs = 0, linear_rhs = 0;
  CVodeGetNumRhsEvals(mem, &rhs);
  if (impl_->linear) {
    CVodeGetNumLinRhsEvals(mem, &linear_rhs);
    CVodeGetNumJacEvals(mem, &s.jacobian_evaluations);
  }
  s.rhs_evaluations = rhs + linear_rhs;
  CVodeGetNumErrTestFails(mem, &s.error_test_failures);
  CVodeGetNumNonlinSolvIters(mem, &s.nonlinear_iterations);
  CVodeGetNumNonlinSolvConvFails(mem, &s.nonlinear_failures);
  if (impl_->callbacks.root_count) CVodeGetNumGEvals(mem, &s.root_evaluations);
  CVodeGetLastStep(mem, &s.last_step);
  CVodeGetLastOrder(mem, &s.last_order);
  return s;
}

}  // namespace rdea::ode
