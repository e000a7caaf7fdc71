// The only file of liquefy that includes SUNDIALS headers. Set-up follows the SUNDIALS
// examples' fixed order: context, vectors, CVodeCreate, CVodeInit, tolerances, matrix and
// linear solver, Jacobian, roots; every return code is checked and reported by name.
#include "liquefy/sinking/cvode_integrator.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>

#include "liquefy/core/error.hpp"

namespace liquefy::sinking {
namespace {

std::string flag_name(int flag) {
  char* name = CVodeGetReturnFlagName(flag);  // malloc'd by SUNDIALS
  std::string out = name ? name : std::to_string(flag);
  std::free(name);
  return out;
}

void check(int flag, const char* call) {
  if (flag < 0) throw NumericalError("cvode-bdf", call, flag_name(flag), std::string());
}

template <class T>
T* check_ptr(T* p, const char* call) {
  if (!p) throw NumericalError("cvode-bdf", call, "NULL", std::string());
  return p;
}

// The events CVODE can locate. Only those a schedule needs are registered: each active
// root function costs CVODE an interpolation and a sign check per step (about 15 % of
// the work of a lab-scene trajectory for three of them).
enum Root { root_settled = 0, root_full = 1, root_bottom = 2, n_roots = 3 };

// What the C callbacks see through user_data.
struct CallbackData {
  const SinkingProblem* problem = nullptr;
  const Schedule* schedule = nullptr;
  double height = 0.0;
  std::array<Root, n_roots> active{};  // the registered root functions, in CVODE's order
  int n_active = 0;
};

int rhs_fn(sunrealtype, N_Vector y, N_Vector ydot, void* data) {
  const auto* d = static_cast<const CallbackData*>(data);
  const double* yy = N_VGetArrayPointer(y);
  if (!std::isfinite(yy[0])) return 1;  // recoverable: CVODE retries with a smaller step
  rhs(*d->problem, yy, N_VGetArrayPointer(ydot));
  return 0;
}

int jac_fn(sunrealtype, N_Vector y, N_Vector, SUNMatrix J, void* data, N_Vector, N_Vector, N_Vector) {
  const auto* d = static_cast<const CallbackData*>(data);
  const int n = model_dimension(d->problem->model);
  std::array<double, 4> jac{};
  jacobian(*d->problem, N_VGetArrayPointer(y), jac.data());
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) SM_ELEMENT_D(J, i, j) = jac[static_cast<std::size_t>(i * n + j)];
  return 0;
}

// The active event functions; all cross zero downward (+ to -).
int root_fn(sunrealtype, N_Vector y, sunrealtype* gout, void* data) {
  const auto* d = static_cast<const CallbackData*>(data);
  const double* yy = N_VGetArrayPointer(y);
  const double h = yy[0];
  const auto& s = *d->schedule;
  const auto& p = d->problem->p;
  std::array<double, n_roots> g{};
  if (s.settle_tolerance && p.h_eq) {
    // Settled when the distance to h_eq is within the tolerance and, for the inertial model
    // (the only one whose state holds a velocity), so is the distance the velocity would
    // cover in one relaxation time: an inertial intruder that overshoots h_eq passes the
    // band fast and is not yet settled. Continuous, so CVODE can locate it.
    double dist = std::abs(*p.h_eq - h);
    if (model_dimension(d->problem->model) == 2) dist = std::max(dist, std::abs(yy[1]) * p.tau);
    g[root_settled] = dist / std::abs(*p.h_eq - s.h0) - *s.settle_tolerance;
  } else {
    g[root_settled] = 1.0;
  }
  g[root_full] = d->height - h;
  g[root_bottom] = s.bottom_depth ? *s.bottom_depth - h : 1.0;
  for (int i = 0; i < d->n_active; ++i) gout[i] = g[d->active[static_cast<std::size_t>(i)]];
  return 0;
}

void silent_error_handler(int, const char*, const char*, char* msg, void* data) {
  // Library code never prints: keep CVODE's last message for the result instead.
  *static_cast<std::string*>(data) = msg ? msg : "";
}

}  // namespace

// One CVODE instance for one state dimension.
struct CvodeWorkspace {
  int dim = 0;
  N_Vector y = nullptr;
  N_Vector abstol = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  void* mem = nullptr;
  int n_roots_registered = 0;

  CvodeWorkspace(int n, SUNContext ctx, CallbackData* data, std::string* last_message) : dim(n) {
    y = check_ptr(N_VNew_Serial(n, ctx), "N_VNew_Serial");
    abstol = check_ptr(N_VNew_Serial(n, ctx), "N_VNew_Serial");
    N_VConst(0.0, y);
    N_VConst(1.0, abstol);
    mem = check_ptr(CVodeCreate(CV_BDF, ctx), "CVodeCreate");
    check(CVodeSetErrHandlerFn(mem, silent_error_handler, last_message), "CVodeSetErrHandlerFn");
    check(CVodeInit(mem, rhs_fn, 0.0, y), "CVodeInit");
    check(CVodeSVtolerances(mem, 1e-6, abstol), "CVodeSVtolerances");
    check(CVodeSetUserData(mem, data), "CVodeSetUserData");
    A = check_ptr(SUNDenseMatrix(n, n, ctx), "SUNDenseMatrix");
    LS = check_ptr(SUNLinSol_Dense(y, A, ctx), "SUNLinSol_Dense");
    check(CVodeSetLinearSolver(mem, LS, A), "CVodeSetLinearSolver");
    check(CVodeSetJacFn(mem, jac_fn), "CVodeSetJacFn");
  }

  // Registers the active roots; CVODE reallocates only when their number changes, so
  // repeated solves of one kind of scene allocate nothing.
  void set_roots(int n) {
    if (n != n_roots_registered) {
      check(CVodeRootInit(mem, n, n > 0 ? root_fn : nullptr), "CVodeRootInit");
      n_roots_registered = n;
    }
    if (n > 0) {
      std::array<int, n_roots> dirs{-1, -1, -1};
      check(CVodeSetRootDirection(mem, dirs.data()), "CVodeSetRootDirection");
    }
  }
  ~CvodeWorkspace() {
    CVodeFree(&mem);
    SUNLinSolFree(LS);
    SUNMatDestroy(A);
    N_VDestroy(abstol);
    N_VDestroy(y);
  }
  CvodeWorkspace(const CvodeWorkspace&) = delete;
  CvodeWorkspace& operator=(const CvodeWorkspace&) = delete;
};

struct CvodeIntegrator::Impl {
  IntegratorOptions options;
  SUNContext ctx = nullptr;
  CallbackData data;
  std::string last_message;
  std::array<std::unique_ptr<CvodeWorkspace>, 3> by_dim;  // index = state dimension

  explicit Impl(const IntegratorOptions& o) : options(o) {
    check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
  }
  ~Impl() {
    for (auto& w : by_dim) w.reset();  // before the context they were created in
    SUNContext_Free(&ctx);
  }
  CvodeWorkspace& workspace(int dim) {
    auto& w = by_dim[static_cast<std::size_t>(dim)];
    if (!w) w = std::make_unique<CvodeWorkspace>(dim, ctx, &data, &last_message);
    return *w;
  }
};

CvodeIntegrator::CvodeIntegrator(const IntegratorOptions& options)
    : impl_(std::make_unique<Impl>(options)) {}
CvodeIntegrator::~CvodeIntegrator() = default;

bool CvodeIntegrator::supports(const SinkingProblem& problem, const Schedule&, std::string* why) const {
  if (problem.model == Model::linear && !problem.p.h_eq) {
    if (why) *why = "the linear model needs an isostatic equilibrium (rho_B < rho_eff)";
    return false;
  }
  return true;
}

void CvodeIntegrator::integrate(const SinkingProblem& problem, const Schedule& schedule,
                                IntegrationResult& out) {
  out.clear();
  check_schedule(schedule);
  std::string why;
  if (!supports(problem, schedule, &why)) throw ConfigError("", "--integrator cvode-bdf", why);

  auto& d = impl_->data;
  d.problem = &problem;
  d.schedule = &schedule;
  d.height = physics::shape_height(problem.p.shape);
  const int n = model_dimension(problem.model);
  CvodeWorkspace& w = impl_->workspace(n);
  double* y = N_VGetArrayPointer(w.y);
  double* atol = N_VGetArrayPointer(w.abstol);
  y[0] = schedule.h0;
  atol[0] = absolute_tolerance(impl_->options, problem);
  if (n == 2) {
    y[1] = schedule.v0;
    // Velocities scale as lengths over the drag's relaxation time.
    atol[1] = atol[0] / problem.p.tau;
  }

  auto record = [&](double t) {
    out.t.push_back(t);
    out.h.push_back(y[0]);
    out.v.push_back(n == 2 ? y[1] : 0.0);
    if (n == 1) rhs(problem, y, &out.v.back());  // overdamped: v = h'(h)
  };
  record(0.0);
  out.t_reached = 0.0;
  if (schedule.h0 >= d.height) out.t_full_immersion = 0.0;

  // Already within the settling band at the start: nothing to integrate.
  const auto& heq = problem.p.h_eq;
  if (schedule.settle_tolerance && heq && std::abs(*heq - schedule.h0) <= 1e-14 * d.height) {
    out.status = IntegrationStatus::settled;
    out.t_settled = 0.0;
    return;
  }

  // Already fully immersed where that ends the run (sinking through, no layer bottom).
  if (schedule.stop_at_full_immersion && schedule.h0 >= d.height) {
    out.status = IntegrationStatus::fully_immersed;
    return;
  }

  // CVodeInit copied the workspace's placeholder state: every trajectory re-initialises.
  check(CVodeReInit(w.mem, 0.0, w.y), "CVodeReInit");
  d.n_active = 0;
  if (schedule.settle_tolerance && heq) d.active[static_cast<std::size_t>(d.n_active++)] = root_settled;
  if (schedule.h0 < d.height) d.active[static_cast<std::size_t>(d.n_active++)] = root_full;
  if (schedule.bottom_depth) d.active[static_cast<std::size_t>(d.n_active++)] = root_bottom;
  w.set_roots(d.n_active);
  check(CVodeSVtolerances(w.mem, impl_->options.rtol, w.abstol), "CVodeSVtolerances");
  check(CVodeSetStopTime(w.mem, schedule.t_end), "CVodeSetStopTime");

  const double dt_out = schedule.output_interval;
  // check_schedule bounded t_end / dt_out by max_schedule_points, far inside a long: the cast
  // is defined. Checked again here, since an out-of-range cast is undefined behaviour.
  const double n_out_real = std::ceil(schedule.t_end / dt_out - 1e-9);
  if (!(n_out_real <= max_schedule_points))
    throw ConfigError("", "schedule.output_interval", "gives " + fmt(n_out_real) + " output points, violates <= " + fmt(max_schedule_points));
  const long n_out = std::max(1L, static_cast<long>(n_out_real));
  long steps_used = 0;
  out.status = schedule.t_end_is_cap ? IntegrationStatus::time_cap : IntegrationStatus::reached_end;
  for (long k = 1; k <= n_out;) {
    const double tout = k == n_out ? schedule.t_end : static_cast<double>(k) * dt_out;
    // The step budget is per trajectory, not per output interval.
    check(CVodeSetMaxNumSteps(w.mem, std::max(1L, impl_->options.max_steps - steps_used)),
          "CVodeSetMaxNumSteps");
    double t = 0.0;
    const int flag = CVode(w.mem, tout, w.y, &t, CV_NORMAL);
    long nst = 0;
    CVodeGetNumSteps(w.mem, &nst);
    steps_used = nst;
    out.t_reached = t;
    if (flag < 0) {
      out.status = flag == CV_TOO_MUCH_WORK ? IntegrationStatus::step_limit
                                            : IntegrationStatus::failed;
      out.message = "CVode returned " + flag_name(flag) + " at t = " + fmt(t) + " s" +
                    (impl_->last_message.empty() ? "" : ": " + impl_->last_message);
      record(t);
      break;
    }
    record(t);
    if (flag == CV_ROOT_RETURN) {
      std::array<int, n_roots> info{}, found{};
      check(CVodeGetRootInfo(w.mem, info.data()), "CVodeGetRootInfo");
      for (int i = 0; i < d.n_active; ++i) found[d.active[static_cast<std::size_t>(i)]] = info[static_cast<std::size_t>(i)];
      if (found[root_full] && !out.t_full_immersion) out.t_full_immersion = t;
      if (found[root_settled]) {
        out.t_settled = t;
        out.status = IntegrationStatus::settled;
        break;
      }
      if (found[root_bottom]) {
        out.t_bottom = t;
        out.status = IntegrationStatus::reached_bottom;
        break;
      }
      if (found[root_full] && schedule.stop_at_full_immersion) {
        out.status = IntegrationStatus::fully_immersed;
        break;
      }
      if (t < tout * (1.0 - 1e-12)) continue;  // same tout again: the root lay before it
    }
    ++k;
  }

  auto& st = out.stats;
  CVodeGetNumSteps(w.mem, &st.steps);
  CVodeGetNumRhsEvals(w.mem, &st.rhs_evals);
  CVodeGetNumJacEvals(w.mem, &st.jac_evals);
  CVodeGetNumErrTestFails(w.mem, &st.error_test_failures);
  CVodeGetNumNonlinSolvConvFails(w.mem, &st.nonlinear_failures);
}

}  // namespace liquefy::sinking
