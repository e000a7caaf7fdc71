// The CVODES backend of fit's forward sensitivities: the only file that includes CVODES. The
// callbacks are plain arithmetic (nothing in them throws), and every CVODES return code is
// checked here and turned into a NumericalError after the C call has returned, so no exception
// crosses the C library.
//
// For a parameter theta that moves the ODE's parameters P by dP/dtheta, s = dy/dtheta obeys
//   s' = (df/dy) s + sum_j (df/dP_j) dP_j/dtheta,  s(0) = 0
// (the start, at rest at h0, does not depend on theta). df/dy is sinking::jacobian; df/dP is
// written out below for each model.
#include "sensitivity.hpp"

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>

#include "liquefy/core/error.hpp"
#include "liquefy/physics/shape.hpp"

namespace liquefy::fit::detail {

namespace {

struct Data {
  const sinking::SinkingProblem* problem = nullptr;
  std::span<const ParameterMotion> motions;
  std::string last_message;
};

// d f / d theta at y for the motion m: the explicit dependence of the right-hand side on theta.
void explicit_derivative(const sinking::SinkingProblem& prob, const double* y, const ParameterMotion& m, double* out) {
  const auto& p = prob.p;
  switch (prob.model) {
    case sinking::Model::inertial: {
      // v' = (g (M - rho_eff V_im(h)) - alpha v) / M
      out[0] = 0.0;
      out[1] = (-p.g * physics::immersed_volume(p.shape, y[0]) * m.rho_eff - y[1] * m.alpha) / p.mass;
      return;
    }
    case sinking::Model::overdamped: {
      // h' = g (M - rho_eff V_im(h)) / alpha
      const double f = sinking::net_force(p, y[0]) / p.alpha;
      out[0] = -p.g * physics::immersed_volume(p.shape, y[0]) / p.alpha * m.rho_eff - f / p.alpha * m.alpha;
      return;
    }
    case sinking::Model::linear: {
      // h' = (h_eq - h) / tau
      const double f = (*p.h_eq - y[0]) / p.tau;
      out[0] = m.h_eq / p.tau - f / p.tau * m.tau;
      return;
    }
  }
}

// s' for one sensitivity s at state y.
void sensitivity_rhs(const sinking::SinkingProblem& prob, const double* y, const double* s, const ParameterMotion& m,
                     double* ds) {
  const int n = sinking::model_dimension(prob.model);
  std::array<double, 4> jac{};
  sinking::jacobian(prob, y, jac.data());
  std::array<double, 2> b{};
  explicit_derivative(prob, y, m, b.data());
  for (int i = 0; i < n; ++i) {
    double v = b[static_cast<std::size_t>(i)];
    for (int j = 0; j < n; ++j) v += jac[static_cast<std::size_t>(i * n + j)] * s[j];
    ds[i] = v;
  }
}

int rhs_fn(sunrealtype, N_Vector y, N_Vector ydot, void* user) {
  const auto* d = static_cast<const Data*>(user);
  const double* yy = N_VGetArrayPointer(y);
  if (!std::isfinite(yy[0])) return 1;  // recoverable: CVODES retries with a smaller step
  sinking::rhs(*d->problem, yy, N_VGetArrayPointer(ydot));
  return 0;
}

int jac_fn(sunrealtype, N_Vector y, N_Vector, SUNMatrix J, void* user, N_Vector, N_Vector, N_Vector) {
  const auto* d = static_cast<const Data*>(user);
  const int n = sinking::model_dimension(d->problem->model);
  std::array<double, 4> jac{};
  sinking::jacobian(*d->problem, N_VGetArrayPointer(y), jac.data());
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) SM_ELEMENT_D(J, i, j) = jac[static_cast<std::size_t>(i * n + j)];
  return 0;
}

int sens_fn(int ns, sunrealtype, N_Vector y, N_Vector, N_Vector* yS, N_Vector* ySdot, void* user, N_Vector, N_Vector) {
  const auto* d = static_cast<const Data*>(user);
  const double* yy = N_VGetArrayPointer(y);
  if (!std::isfinite(yy[0])) return 1;
  for (int k = 0; k < ns; ++k)
    sensitivity_rhs(*d->problem, yy, N_VGetArrayPointer(yS[k]), d->motions[static_cast<std::size_t>(k)],
                    N_VGetArrayPointer(ySdot[k]));
  return 0;
}

void silent(int, const char*, const char*, char* msg, void* user) {
  if (user && msg) *static_cast<std::string*>(user) = msg;
}

// Everything CVODES allocates for one solve, released in any case.
struct Workspace {
  SUNContext ctx = nullptr;
  void* mem = nullptr;
  N_Vector y = nullptr, abstol = nullptr;
  N_Vector* yS = nullptr;
  int ns = 0;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  ~Workspace() {
    if (mem) CVodeFree(&mem);
    if (yS) N_VDestroyVectorArray(yS, ns);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (abstol) N_VDestroy(abstol);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }
};

}  // namespace

void solve_with_sensitivities(const sinking::SinkingProblem& problem, double h0, std::span<const double> tq,
                              std::span<const ParameterMotion> motions, double rtol, long max_steps,
                              Sensitivities& out) {
  const int n = sinking::model_dimension(problem.model);
  const int ns = static_cast<int>(motions.size());
  const std::size_t nq = tq.size();
  out.h.assign(nq, h0);
  out.dh.assign(nq, 0.0);
  out.s.assign(motions.size(), std::vector<double>(nq, 0.0));
  out.ds.assign(motions.size(), std::vector<double>(nq, 0.0));
  if (nq == 0) return;
  if (problem.model == sinking::Model::linear && !problem.p.h_eq)
    throw ConfigError("", "--model", "= linear needs an isostatic equilibrium (rho_B < rho_eff)");

  Data data;
  data.problem = &problem;
  data.motions = motions;
  Workspace w;
  w.ns = ns;
  auto check = [&](int flag, const char* call) {
    if (flag < 0) {
      // CVodeGetReturnFlagName returns a malloc'd string: copy it, then free it.
      std::unique_ptr<char, decltype(&std::free)> name(CVodeGetReturnFlagName(flag), &std::free);
      throw NumericalError("cvodes", call, name ? name.get() : std::to_string(flag), std::nan(""), data.last_message);
    }
  };
  auto check_ptr = [&](const void* p, const char* call) {
    if (!p) throw NumericalError("cvodes", call, "NULL", std::nan(""), "allocation failed");
  };
  check(SUNContext_Create(nullptr, &w.ctx), "SUNContext_Create");
  w.y = N_VNew_Serial(n, w.ctx);
  w.abstol = N_VNew_Serial(n, w.ctx);
  check_ptr(w.y, "N_VNew_Serial");
  check_ptr(w.abstol, "N_VNew_Serial");
  double* y = N_VGetArrayPointer(w.y);
  double* atol = N_VGetArrayPointer(w.abstol);
  y[0] = h0;
  atol[0] = rtol * physics::shape_height(problem.p.shape);
  if (n == 2) {
    y[1] = 0.0;
    atol[1] = atol[0] / problem.p.tau;  // velocities: lengths over the relaxation time
  }
  w.mem = CVodeCreate(CV_BDF, w.ctx);
  check_ptr(w.mem, "CVodeCreate");
  check(CVodeSetErrHandlerFn(w.mem, silent, &data.last_message), "CVodeSetErrHandlerFn");
  check(CVodeInit(w.mem, rhs_fn, 0.0, w.y), "CVodeInit");
  check(CVodeSVtolerances(w.mem, rtol, w.abstol), "CVodeSVtolerances");
  check(CVodeSetUserData(w.mem, &data), "CVodeSetUserData");
  check(CVodeSetMaxNumSteps(w.mem, max_steps), "CVodeSetMaxNumSteps");
  check(CVodeSetStopTime(w.mem, tq.back()), "CVodeSetStopTime");
  w.A = SUNDenseMatrix(n, n, w.ctx);
  check_ptr(w.A, "SUNDenseMatrix");
  w.LS = SUNLinSol_Dense(w.y, w.A, w.ctx);
  check_ptr(w.LS, "SUNLinSol_Dense");
  check(CVodeSetLinearSolver(w.mem, w.LS, w.A), "CVodeSetLinearSolver");
  check(CVodeSetJacFn(w.mem, jac_fn), "CVodeSetJacFn");
  if (ns > 0) {
    w.yS = N_VCloneVectorArray(ns, w.y);
    check_ptr(w.yS, "N_VCloneVectorArray");
    for (int k = 0; k < ns; ++k) N_VConst(0.0, w.yS[k]);
    check(CVodeSensInit(w.mem, ns, CV_STAGGERED, sens_fn, w.yS), "CVodeSensInit");
    // The sensitivities' tolerances estimated from the state's (CVODES' EE: no parameter
    // scale given, so each d y / d theta gets the state's own tolerances).
    check(CVodeSensEEtolerances(w.mem), "CVodeSensEEtolerances");
    check(CVodeSetSensErrCon(w.mem, SUNTRUE), "CVodeSetSensErrCon");
  }

  std::array<double, 2> s{}, ds{}, f{};
  double t = 0.0;
  for (std::size_t q = 0; q < nq; ++q) {
    if (tq[q] <= 0.0) {
      // At rest at the start (h0, v = 0, s = 0): the slopes there, for an interpolant from 0.
      const std::array<double, 2> rest{h0, 0.0};
      sinking::rhs(problem, rest.data(), f.data());
      out.dh[q] = f[0];
      s.fill(0.0);
      for (int k = 0; k < ns; ++k) {
        sensitivity_rhs(problem, rest.data(), s.data(), motions[static_cast<std::size_t>(k)], ds.data());
        out.ds[static_cast<std::size_t>(k)][q] = ds[0];
      }
      continue;
    }
    check(CVode(w.mem, tq[q], w.y, &t, CV_NORMAL), "CVode");
    long steps = 0;
    CVodeGetNumSteps(w.mem, &steps);
    if (steps > max_steps)
      throw NumericalError("cvodes", "CVode", "CV_TOO_MUCH_WORK", t,
                           std::to_string(steps) + " steps in all, more than max_steps = " + std::to_string(max_steps));
    out.h[q] = y[0];
    sinking::rhs(problem, y, f.data());
    out.dh[q] = f[0];
    if (ns > 0) {
      check(CVodeGetSens(w.mem, &t, w.yS), "CVodeGetSens");
      for (int k = 0; k < ns; ++k) {
        const double* sk = N_VGetArrayPointer(w.yS[k]);
        for (int i = 0; i < n; ++i) s[static_cast<std::size_t>(i)] = sk[i];
        sensitivity_rhs(problem, y, s.data(), motions[static_cast<std::size_t>(k)], ds.data());
        out.s[static_cast<std::size_t>(k)][q] = s[0];
        out.ds[static_cast<std::size_t>(k)][q] = ds[0];
      }
    }
  }
}

}  // namespace liquefy::fit::detail
