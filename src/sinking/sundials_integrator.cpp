// The only file of liquefy that includes SUNDIALS headers. Set-up follows the SUNDIALS
// examples' fixed order: context, vectors, Create/Init, tolerances, matrix and linear
// solver, Jacobian, roots; every return code is checked and reported by name.
// CVODE and ARKODE differ only in their function names: each is a Backend below, and one
// driver loop (integrate) serves them all.
#include "liquefy/sinking/sundials_integrator.hpp"
#include "liquefy/sinking/events.hpp"

#include <arkode/arkode_arkstep.h>
#include <arkode/arkode_erkstep.h>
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

std::string_view method_name(SundialsMethod m) {
  switch (m) {
    case SundialsMethod::cvode_bdf: return "cvode-bdf";
    case SundialsMethod::cvode_adams: return "cvode-adams";
    case SundialsMethod::arkode_erk: return "arkode-erk";
    case SundialsMethod::arkode_dirk: return "arkode-dirk";
  }
  return "sundials";
}

// SUNDIALS returns malloc'd names.
std::string take_name(char* name, int flag) {
  std::string out = name ? name : std::to_string(flag);
  std::free(name);
  return out;
}

std::string flag_name(SundialsMethod m, int flag) {
  switch (m) {
    case SundialsMethod::cvode_bdf:
    case SundialsMethod::cvode_adams: return take_name(CVodeGetReturnFlagName(flag), flag);
    case SundialsMethod::arkode_erk: return take_name(ERKStepGetReturnFlagName(flag), flag);
    case SundialsMethod::arkode_dirk: return take_name(ARKStepGetReturnFlagName(flag), flag);
  }
  return std::to_string(flag);
}

struct Checker {
  SundialsMethod method;
  void operator()(int flag, const char* call) const {
    if (flag < 0) throw NumericalError(std::string(method_name(method)), call, flag_name(method, flag), std::string());
  }
  template <class T>
  T* ptr(T* p, const char* call) const {
    if (!p) throw NumericalError(std::string(method_name(method)), call, "NULL", std::string());
    return p;
  }
};

// What the C callbacks see through user_data. Only the events a schedule watches are
// registered as root functions: each costs an interpolation and a sign check per step (about
// 15 % of the work of a lab-scene trajectory for three of them).
struct CallbackData {
  const SinkingProblem* problem = nullptr;
  const ScheduleEvents* events = nullptr;
  std::array<Event, n_events> active{};  // the registered root functions, in SUNDIALS' order
  int n_active = 0;
};

int rhs_fn(sunrealtype, N_Vector y, N_Vector ydot, void* data) {
  const auto* d = static_cast<const CallbackData*>(data);
  const double* yy = N_VGetArrayPointer(y);
  if (!std::isfinite(yy[0])) return 1;  // recoverable: the solver retries with a smaller step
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

// The active event functions (events.hpp); all cross zero downward (+ to -).
int root_fn(sunrealtype, N_Vector y, sunrealtype* gout, void* data) {
  const auto* d = static_cast<const CallbackData*>(data);
  const double* yy = N_VGetArrayPointer(y);
  for (int i = 0; i < d->n_active; ++i) gout[i] = d->events->g(d->active[static_cast<std::size_t>(i)], yy);
  return 0;
}

void silent_error_handler(int, const char*, const char*, char* msg, void* data) {
  // Library code never prints: keep the solver's last message for the result instead.
  *static_cast<std::string*>(data) = msg ? msg : "";
}

// What the driver needs of one SUNDIALS package, with the package's flags mapped to these.
enum class Outcome { reached, root, too_much_work, failed };

// One SUNDIALS package's entry points under the names the driver uses. CVODE, ERKStep and
// ARKStep take the same arguments for all but creation, re-initialisation and the right-hand
// side counts (their callback types have one signature), so each package is a table of its
// own functions: the workspace below calls through it, with no branch on the package.
struct Backend {
  const char* prefix;  // "CVode", "ERKStep", "ARKStep": the functions' names in messages
  void* (*create)(SundialsMethod, SUNContext, N_Vector y, const Checker&);  // and Init, where separate
  int (*reinit)(void* mem, N_Vector y);
  int (*set_err_handler)(void*, CVErrHandlerFn, void*);
  int (*sv_tolerances)(void*, sunrealtype, N_Vector);
  int (*set_user_data)(void*, void*);
  int (*set_linear_solver)(void*, SUNLinearSolver, SUNMatrix);  // null: explicit, no Newton iteration
  int (*set_jac_fn)(void*, CVLsJacFn);
  int (*root_init)(void*, int, CVRootFn);
  int (*set_root_direction)(void*, int*);
  int (*set_stop_time)(void*, sunrealtype);
  int (*set_max_num_steps)(void*, long);
  int (*evolve)(void*, sunrealtype, N_Vector, sunrealtype*, int);
  int (*get_root_info)(void*, int*);
  int (*get_num_steps)(void*, long*);
  void (*stats)(void*, IntegratorStats&);  // all but the steps
  void (*free)(void**);
  // ARKODE's ReInit may drop the root data: register the roots for every trajectory.
  bool roots_every_trajectory;
};

const Backend cvode{"CVode",
                    [](SundialsMethod m, SUNContext ctx, N_Vector y, const Checker& check) {
                      void* mem = check.ptr(CVodeCreate(m == SundialsMethod::cvode_bdf ? CV_BDF : CV_ADAMS, ctx),
                                            "CVodeCreate");
                      check(CVodeInit(mem, rhs_fn, 0.0, y), "CVodeInit");
                      return mem;
                    },
                    [](void* mem, N_Vector y) { return CVodeReInit(mem, 0.0, y); },
                    CVodeSetErrHandlerFn,
                    CVodeSVtolerances,
                    CVodeSetUserData,
                    CVodeSetLinearSolver,
                    CVodeSetJacFn,
                    CVodeRootInit,
                    CVodeSetRootDirection,
                    CVodeSetStopTime,
                    CVodeSetMaxNumSteps,
                    CVode,
                    CVodeGetRootInfo,
                    CVodeGetNumSteps,
                    [](void* mem, IntegratorStats& st) {
                      CVodeGetNumRhsEvals(mem, &st.rhs_evals);
                      CVodeGetNumJacEvals(mem, &st.jac_evals);
                      CVodeGetNumErrTestFails(mem, &st.error_test_failures);
                      CVodeGetNumNonlinSolvConvFails(mem, &st.nonlinear_failures);
                    },
                    CVodeFree,
                    false};

const Backend erkstep{"ERKStep",
                      [](SundialsMethod, SUNContext ctx, N_Vector y, const Checker& check) {
                        return check.ptr(ERKStepCreate(rhs_fn, 0.0, y, ctx), "ERKStepCreate");
                      },
                      [](void* mem, N_Vector y) { return ERKStepReInit(mem, rhs_fn, 0.0, y); },
                      ERKStepSetErrHandlerFn,
                      ERKStepSVtolerances,
                      ERKStepSetUserData,
                      nullptr,
                      nullptr,
                      ERKStepRootInit,
                      ERKStepSetRootDirection,
                      ERKStepSetStopTime,
                      ERKStepSetMaxNumSteps,
                      ERKStepEvolve,
                      ERKStepGetRootInfo,
                      ERKStepGetNumSteps,
                      [](void* mem, IntegratorStats& st) {
                        ERKStepGetNumRhsEvals(mem, &st.rhs_evals);
                        ERKStepGetNumErrTestFails(mem, &st.error_test_failures);
                      },
                      ERKStepFree,
                      true};

// Fully implicit: the whole right-hand side is fi (fe = NULL), the default DIRK table.
const Backend arkstep{"ARKStep",
                      [](SundialsMethod, SUNContext ctx, N_Vector y, const Checker& check) {
                        return check.ptr(ARKStepCreate(nullptr, rhs_fn, 0.0, y, ctx), "ARKStepCreate");
                      },
                      [](void* mem, N_Vector y) { return ARKStepReInit(mem, nullptr, rhs_fn, 0.0, y); },
                      ARKStepSetErrHandlerFn,
                      ARKStepSVtolerances,
                      ARKStepSetUserData,
                      ARKStepSetLinearSolver,
                      ARKStepSetJacFn,
                      ARKStepRootInit,
                      ARKStepSetRootDirection,
                      ARKStepSetStopTime,
                      ARKStepSetMaxNumSteps,
                      ARKStepEvolve,
                      ARKStepGetRootInfo,
                      ARKStepGetNumSteps,
                      [](void* mem, IntegratorStats& st) {
                        long fe = 0, fi = 0;
                        ARKStepGetNumRhsEvals(mem, &fe, &fi);
                        st.rhs_evals = fe + fi;
                        ARKStepGetNumJacEvals(mem, &st.jac_evals);
                        ARKStepGetNumErrTestFails(mem, &st.error_test_failures);
                        ARKStepGetNumNonlinSolvConvFails(mem, &st.nonlinear_failures);
                      },
                      ARKStepFree,
                      true};

const Backend& backend_of(SundialsMethod m) {
  switch (m) {
    case SundialsMethod::cvode_bdf:
    case SundialsMethod::cvode_adams: return cvode;
    case SundialsMethod::arkode_erk: return erkstep;
    case SundialsMethod::arkode_dirk: return arkstep;
  }
  return cvode;
}

// One SUNDIALS memory for one state dimension and method.
struct SundialsWorkspace {
  SundialsMethod method;
  const Backend& b;
  Checker check;
  int dim = 0;
  N_Vector y = nullptr;
  N_Vector abstol = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  void* mem = nullptr;
  int n_roots_registered = -1;

  // "CVodeSVtolerances": the call's name, for messages.
  [[nodiscard]] std::string call(const char* what) const { return std::string(b.prefix) + what; }
  void checked(int flag, const char* what) const { check(flag, call(what).c_str()); }

  SundialsWorkspace(SundialsMethod m, int n, SUNContext ctx, CallbackData* data, std::string* last_message)
      : method(m), b(backend_of(m)), check{m}, dim(n) {
    y = check.ptr(N_VNew_Serial(n, ctx), "N_VNew_Serial");
    abstol = check.ptr(N_VNew_Serial(n, ctx), "N_VNew_Serial");
    N_VConst(0.0, y);
    N_VConst(1.0, abstol);
    mem = b.create(method, ctx, y, check);
    checked(b.set_err_handler(mem, silent_error_handler, last_message), "SetErrHandlerFn");
    checked(b.sv_tolerances(mem, 1e-6, abstol), "SVtolerances");
    checked(b.set_user_data(mem, data), "SetUserData");
    if (b.set_linear_solver) {
      A = check.ptr(SUNDenseMatrix(n, n, ctx), "SUNDenseMatrix");
      LS = check.ptr(SUNLinSol_Dense(y, A, ctx), "SUNLinSol_Dense");
      checked(b.set_linear_solver(mem, LS, A), "SetLinearSolver");
      checked(b.set_jac_fn(mem, jac_fn), "SetJacFn");
    }
  }
  ~SundialsWorkspace() {
    b.free(&mem);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    N_VDestroy(abstol);
    N_VDestroy(y);
  }
  SundialsWorkspace(const SundialsWorkspace&) = delete;
  SundialsWorkspace& operator=(const SundialsWorkspace&) = delete;

  // A new trajectory from y at t = 0: the packages copied the placeholder state at Init.
  void reinit() { checked(b.reinit(mem, y), "ReInit"); }

  // Registers the active roots; CVODE reallocates only when their number changes, so
  // repeated solves of one kind of scene allocate nothing.
  void set_roots(int n) {
    if (n != n_roots_registered || b.roots_every_trajectory) {
      checked(b.root_init(mem, n, n > 0 ? root_fn : nullptr), "RootInit");
      n_roots_registered = n;
    }
    if (n > 0) {
      std::array<int, n_events> dirs{-1, -1, -1};
      checked(b.set_root_direction(mem, dirs.data()), "SetRootDirection");
    }
  }

  // ARKStep only, per trajectory: stage derivatives deduced from the Newton update rather
  // than evaluated at the stage. Evaluating fi there multiplies the nonlinear solver's
  // residual by the stiffness (alpha / m, up to 1e11 / s on the stiffness chart), which
  // swamped the error estimate and failed the error test repeatedly (ARK_ERR_FAILURE); on
  // mild problems the deduced form cost accuracy (8e-6 instead of 1e-9 on the linear model).
  void set_deduce_implicit_rhs(bool on) {
    if (method == SundialsMethod::arkode_dirk)
      check(ARKStepSetDeduceImplicitRhs(mem, on ? SUNTRUE : SUNFALSE), "ARKStepSetDeduceImplicitRhs");
  }

  void set_tolerances(double rtol) { checked(b.sv_tolerances(mem, rtol, abstol), "SVtolerances"); }
  void set_stop_time(double t) { checked(b.set_stop_time(mem, t), "SetStopTime"); }
  void set_max_steps(long n) { checked(b.set_max_num_steps(mem, n), "SetMaxNumSteps"); }

  // One call to the package's solver towards tout; its raw flag in *flag for messages.
  Outcome evolve(double tout, double* t, int* flag) {
    // CV_NORMAL and ARK_NORMAL are both 1, CV_TOO_MUCH_WORK and ARK_TOO_MUCH_WORK -1,
    // CV_ROOT_RETURN and ARK_ROOT_RETURN 2.
    static_assert(CV_NORMAL == ARK_NORMAL && CV_TOO_MUCH_WORK == ARK_TOO_MUCH_WORK &&
                  CV_ROOT_RETURN == ARK_ROOT_RETURN);
    *flag = b.evolve(mem, tout, y, t, CV_NORMAL);
    if (*flag == CV_TOO_MUCH_WORK) return Outcome::too_much_work;
    if (*flag < 0) return Outcome::failed;
    return *flag == CV_ROOT_RETURN ? Outcome::root : Outcome::reached;
  }

  void root_info(int* info) { checked(b.get_root_info(mem, info), "GetRootInfo"); }

  [[nodiscard]] long steps() const {
    long n = 0;
    b.get_num_steps(mem, &n);
    return n;
  }

  void stats(IntegratorStats& st) const {
    st.steps = steps();
    b.stats(mem, st);
  }
};

}  // namespace

struct SundialsIntegrator::Impl {
  IntegratorOptions options;
  SundialsMethod method;
  SUNContext ctx = nullptr;
  CallbackData data;
  std::string last_message;
  std::array<std::unique_ptr<SundialsWorkspace>, 3> by_dim;  // index = state dimension

  Impl(const IntegratorOptions& o, SundialsMethod m) : options(o), method(m) {
    Checker{m}(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
  }
  ~Impl() {
    for (auto& w : by_dim) w.reset();  // before the context they were created in
    SUNContext_Free(&ctx);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  SundialsWorkspace& workspace(int dim) {
    auto& w = by_dim[static_cast<std::size_t>(dim)];
    if (!w) w = std::make_unique<SundialsWorkspace>(method, dim, ctx, &data, &last_message);
    return *w;
  }
};

SundialsIntegrator::SundialsIntegrator(const IntegratorOptions& options, SundialsMethod method)
    : impl_(std::make_unique<Impl>(options, method)) {}
SundialsIntegrator::~SundialsIntegrator() = default;

std::string_view SundialsIntegrator::name() const { return method_name(impl_->method); }

std::unique_ptr<Integrator> make_cvode_adams(const IntegratorOptions& o) {
  return std::make_unique<SundialsIntegrator>(o, SundialsMethod::cvode_adams);
}
std::unique_ptr<Integrator> make_arkode_erk(const IntegratorOptions& o) {
  return std::make_unique<SundialsIntegrator>(o, SundialsMethod::arkode_erk);
}
std::unique_ptr<Integrator> make_arkode_dirk(const IntegratorOptions& o) {
  return std::make_unique<SundialsIntegrator>(o, SundialsMethod::arkode_dirk);
}

void SundialsIntegrator::integrate(const SinkingProblem& problem, const Schedule& schedule, IntegrationResult& out) {
  begin(problem, schedule, out);
  const std::string me(name());

  const ScheduleEvents events(problem, schedule);
  auto& d = impl_->data;
  d.problem = &problem;
  d.events = &events;
  const int n = model_dimension(problem.model);
  SundialsWorkspace& w = impl_->workspace(n);
  impl_->last_message.clear();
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
  // Already settled, or fully immersed where that ends the run: nothing to integrate.
  if (events.start(out)) return;

  w.reinit();
  d.n_active = 0;
  for (const Event e : all_events)
    if (events.watched(e)) d.active[static_cast<std::size_t>(d.n_active++)] = e;
  w.set_roots(d.n_active);
  w.set_tolerances(impl_->options.rtol);
  // Stiff: the inertial time m / alpha under 1e-6 of the relaxation time tau.
  w.set_deduce_implicit_rhs(n == 2 && problem.p.mass / problem.p.alpha < 1e-6 * problem.p.tau);
  w.set_stop_time(schedule.t_end);

  const double dt_out = schedule.output_interval;
  // check_schedule bounded t_end / dt_out by max_schedule_points, far inside a long: the cast
  // is defined. Checked again here, since an out-of-range cast is undefined behaviour.
  const double n_out_real = std::ceil(schedule.t_end / dt_out - 1e-9);
  if (!(n_out_real <= max_schedule_points))
    throw ConfigError("", "schedule.output_interval",
                      "gives " + fmt(n_out_real) + " output points, violates <= " + fmt(max_schedule_points));
  const long n_out = std::max(1L, static_cast<long>(n_out_real));
  long steps_used = 0;
  out.status = schedule.t_end_is_cap ? IntegrationStatus::time_cap : IntegrationStatus::reached_end;
  for (long k = 1; k <= n_out;) {
    const double tout = k == n_out ? schedule.t_end : static_cast<double>(k) * dt_out;
    // The step budget is per trajectory, not per output interval.
    w.set_max_steps(std::max(1L, impl_->options.max_steps - steps_used));
    double t = 0.0;
    int flag = 0;
    const Outcome outcome = w.evolve(tout, &t, &flag);
    steps_used = w.steps();
    out.t_reached = t;
    if (outcome == Outcome::too_much_work || outcome == Outcome::failed) {
      out.status = outcome == Outcome::too_much_work ? IntegrationStatus::step_limit : IntegrationStatus::failed;
      out.message =
          me + " returned " + flag_name(impl_->method, flag) + " at t = " + fmt(t) + " s" +
          (outcome == Outcome::too_much_work ? " (solver.max_steps = " + std::to_string(impl_->options.max_steps) + ")"
                                             : "") +
          (impl_->last_message.empty() ? "" : ": " + impl_->last_message);
      record(t);
      break;
    }
    record(t);
    if (outcome == Outcome::root) {
      std::array<int, n_events> info{}, found{};
      w.root_info(info.data());
      for (int i = 0; i < d.n_active; ++i)
        found[static_cast<std::size_t>(d.active[static_cast<std::size_t>(i)])] = info[static_cast<std::size_t>(i)];
      auto met = [&](Event e) { return found[static_cast<std::size_t>(e)] != 0; };
      // Full immersion is recorded where it is met; the first event in all_events' order that
      // ends the run ends it.
      if (met(Event::full_immersion)) events.mark(Event::full_immersion, t, out);
      const auto end =
          std::find_if(all_events.begin(), all_events.end(), [&](Event e) { return met(e) && events.ends_run(e); });
      if (end != all_events.end()) {
        events.mark(*end, t, out);
        break;
      }
      if (t < tout * (1.0 - 1e-12)) continue;  // same tout again: the root lay before it
    }
    ++k;
  }
  w.stats(out.stats);
}

}  // namespace liquefy::sinking
