// GSL odeiv2 and the fixed-step methods behind one step-by-step driver. The only file of
// liquefy that includes gsl_odeiv2.h. The driver owns what the Schedule asks (output
// grid, events, step budget) so that each method is only "one step from t towards tout".
#include "liquefy/sinking/step_integrator.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "liquefy/core/error.hpp"
#include "liquefy/core/root_find.hpp"
#include "liquefy/sinking/events.hpp"

namespace liquefy::sinking {
namespace {

using State = std::array<double, 2>;

std::string_view method_name(StepMethod m) {
  switch (m) {
    case StepMethod::gsl_rk8pd: return "gsl-rk8pd";
    case StepMethod::gsl_rkf45: return "gsl-rkf45";
    case StepMethod::gsl_msbdf: return "gsl-msbdf";
    case StepMethod::euler: return "euler";
    case StepMethod::rk4: return "rk4";
  }
  return "step";
}

bool is_fixed(StepMethod m) { return m == StepMethod::euler || m == StepMethod::rk4; }

// The problem and the evaluation counts, seen by the GSL callbacks through params. The
// callbacks are called by GSL's C code, so nothing may unwind out of them: they are
// arithmetic only (rhs, jacobian), and noexcept keeps them so.
struct Counters {
  const SinkingProblem* problem = nullptr;
  long rhs = 0;
  long jac = 0;
};

int gsl_rhs(double, const double y[], double dydt[], void* params) noexcept {
  auto* c = static_cast<Counters*>(params);
  ++c->rhs;
  // GSL aborts the step on a non-success code: a non-finite state is a failure, reported.
  if (!std::isfinite(y[0])) return GSL_EBADFUNC;
  rhs(*c->problem, y, dydt);
  return GSL_SUCCESS;
}

int gsl_jac(double, const double y[], double* dfdy, double dfdt[], void* params) noexcept {
  auto* c = static_cast<Counters*>(params);
  ++c->jac;
  jacobian(*c->problem, y, dfdy);
  const int n = model_dimension(c->problem->model);
  for (int i = 0; i < n; ++i) dfdt[i] = 0.0;  // autonomous
  return GSL_SUCCESS;
}

// Explicit Euler refused at a step beyond its stability limit (euler_stability_limit), in
// one wording: `what` and `where` say whether the scene or the state at a step was checked,
// `tail` what to lower solver.fixed_step to.
std::string euler_refusal(const std::string& what, double dt, double limit, const std::string& where,
                          const SinkingProblem& problem, const std::string& about, const std::string& tail) {
  const std::string scale = model_dimension(problem.model) == 2
                                ? "; " + about + "2 m/alpha = " + fmt(2.0 * problem.p.mass / problem.p.alpha) + " s"
                                : "; 2 / |J|";
  return what + ": its step " + fmt(dt) + " s exceeds the explicit Euler stability limit " + fmt(limit) + " s (" +
         where + scale + "): lower solver.fixed_step" + tail;
}

// Cubic Hermite interpolant of one step from (t0, y0, f0) to (t1, y1, f1), at t.
State hermite(double t0, double t1, const State& y0, const State& f0, const State& y1, const State& f1, double t,
              int n) {
  const double dt = t1 - t0, s = (t - t0) / dt;
  const double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s);
  const double h01 = s * s * (3 - 2 * s), h11 = s * s * (s - 1);
  State y{};
  for (int i = 0; i < n; ++i)
    y[static_cast<std::size_t>(i)] = h00 * y0[static_cast<std::size_t>(i)] +
                                     h10 * dt * f0[static_cast<std::size_t>(i)] +
                                     h01 * y1[static_cast<std::size_t>(i)] + h11 * dt * f1[static_cast<std::size_t>(i)];
  return y;
}

struct GslDriverFree {
  void operator()(gsl_odeiv2_driver* d) const { gsl_odeiv2_driver_free(d); }
};

}  // namespace

double requested_fixed_step(const IntegratorOptions& options, const Schedule& schedule) {
  return options.fixed_step > 0.0 ? options.fixed_step : default_fixed_step_fraction * schedule.output_interval;
}

double euler_stability_limit(const SinkingProblem& problem, const double* y) {
  std::array<double, 4> j{};
  jacobian(problem, y, j.data());
  const double inf = std::numeric_limits<double>::infinity();
  if (model_dimension(problem.model) == 1) return j[0] < 0.0 ? 2.0 / -j[0] : inf;
  const double tr = j[0] + j[3], det = j[0] * j[3] - j[1] * j[2];
  const double disc = tr * tr - 4.0 * det;
  if (disc >= 0.0) {
    const double sq = std::sqrt(disc);
    double limit = inf;
    for (double lambda : {0.5 * (tr - sq), 0.5 * (tr + sq)})
      if (lambda < 0.0) limit = std::min(limit, 2.0 / -lambda);
    return limit;
  }
  // A complex pair a +- ib: |1 + dt lambda|^2 <= 1 for dt <= -2a / (a^2 + b^2) = -tr / det.
  return tr < 0.0 ? -tr / det : 0.0;
}

struct StepIntegrator::Impl {
  IntegratorOptions options;
  StepMethod method;
  Counters counters;
  gsl_odeiv2_system sys{gsl_rhs, gsl_jac, 1, &counters};
  std::unique_ptr<gsl_odeiv2_driver, GslDriverFree> driver;
  // What the GSL driver was allocated for: its control's per-component scales are fixed
  // at allocation, so a trajectory with other tolerances or time scale allocates anew.
  std::array<double, 4> driver_key{};
  double h_next = 0.0;  // s, GSL's suggested next step
  int dim = 1;

  Impl(const IntegratorOptions& o, StepMethod m) : options(o), method(m) {}

  void prepare_gsl(const SinkingProblem& problem, double atol, double hstart) {
    const std::array<double, 4> key{static_cast<double>(dim), atol, options.rtol, problem.p.tau};
    if (!driver || key != driver_key) {
      sys.dimension = static_cast<std::size_t>(dim);
      const gsl_odeiv2_step_type* type = method == StepMethod::gsl_rk8pd   ? gsl_odeiv2_step_rk8pd
                                         : method == StepMethod::gsl_rkf45 ? gsl_odeiv2_step_rkf45
                                                                           : gsl_odeiv2_step_msbdf;
      // Absolute tolerance atol on h and atol / tau on v, as for SUNDIALS: velocities scale
      // as lengths over the relaxation time. Errors are controlled on y only (a_dydt = 0).
      const std::array<double, 2> scale{1.0, 1.0 / problem.p.tau};
      driver.reset(gsl_odeiv2_driver_alloc_scaled_new(&sys, type, hstart, atol, options.rtol, 1.0, 0.0, scale.data()));
      if (!driver)
        throw NumericalError(std::string(method_name(method)), "gsl_odeiv2_driver_alloc_scaled_new", "NULL",
                             std::string());
      driver_key = key;
    } else {
      gsl_odeiv2_driver_reset_hstart(driver.get(), hstart);
    }
    h_next = hstart;
  }

  // One fixed step of size dt from (t, y).
  void fixed_step(double dt, State& y) {
    const SinkingProblem& pr = *counters.problem;
    State k1{}, k2{}, k3{}, k4{}, tmp{};
    rhs(pr, y.data(), k1.data());
    ++counters.rhs;
    if (method == StepMethod::euler) {
      for (int i = 0; i < dim; ++i) y[static_cast<std::size_t>(i)] += dt * k1[static_cast<std::size_t>(i)];
      return;
    }
    auto stage = [&](const State& k, double c, State& out) {
      for (int i = 0; i < dim; ++i)
        tmp[static_cast<std::size_t>(i)] = y[static_cast<std::size_t>(i)] + c * dt * k[static_cast<std::size_t>(i)];
      rhs(pr, tmp.data(), out.data());
      ++counters.rhs;
    };
    stage(k1, 0.5, k2);
    stage(k2, 0.5, k3);
    stage(k3, 1.0, k4);
    for (int i = 0; i < dim; ++i) {
      const auto u = static_cast<std::size_t>(i);
      y[u] += dt / 6.0 * (k1[u] + 2.0 * k2[u] + 2.0 * k3[u] + k4[u]);
    }
  }
};

StepIntegrator::StepIntegrator(const IntegratorOptions& options, StepMethod method)
    : impl_(std::make_unique<Impl>(options, method)) {}
StepIntegrator::~StepIntegrator() = default;

std::string_view StepIntegrator::name() const { return method_name(impl_->method); }

void StepIntegrator::integrate(const SinkingProblem& problem, const Schedule& schedule, IntegrationResult& out) {
  begin(problem, schedule, out);
  const std::string me(name());
  if (auto ps = impl_->options.problems(); !ps.empty()) throw ConfigError("", "--integrator " + me, ps.front().str());

  Impl& im = *impl_;
  im.counters = {&problem, 0, 0};
  im.dim = model_dimension(problem.model);
  const int n = im.dim;
  const double height = physics::shape_height(problem.p.shape);
  const auto& heq = problem.p.h_eq;
  const ScheduleEvents ev(problem, schedule);
  // A bound no physical trajectory leaves: above the surface by more than the height, or
  // a height below where it could stop (full immersion, or the layer bottom).
  const double h_upper = std::max(2.0 * height, schedule.bottom_depth.value_or(0.0) + height);

  State y{schedule.h0, n == 2 ? schedule.v0 : 0.0};
  double t = 0.0;
  auto record = [&](double tt) {
    out.t.push_back(tt);
    out.h.push_back(y[0]);
    out.v.push_back(y[1]);
    if (n == 1) rhs(problem, y.data(), &out.v.back());  // overdamped: v = h'(h)
  };
  auto finish = [&] {
    out.t_reached = t;
    out.stats.rhs_evals = im.counters.rhs;
    out.stats.jac_evals = im.counters.jac;
    if (im.driver && !is_fixed(im.method))
      out.stats.error_test_failures = static_cast<long>(im.driver->e->failed_steps);
  };
  record(0.0);
  if (ev.start(out)) return;

  const double atol = absolute_tolerance(im.options, problem);
  const double fixed = requested_fixed_step(im.options, schedule);
  if (!is_fixed(im.method)) {
    // A first step well inside the fastest time scale; GSL's control grows it.
    const double fast = std::min({schedule.output_interval, problem.p.tau, problem.p.mass / problem.p.alpha});
    im.prepare_gsl(problem, atol, 1e-3 * fast);
  }

  // Explicit Euler past its stability limit anywhere on the way would amplify the error
  // each step: refused before the first step, with the limit. The Jacobian depends on h
  // only; the path runs from h0 to h_eq (sinking through: to the full height), and an
  // inertial intruder may overshoot up to full immersion.
  if (im.method == StepMethod::euler) {
    const double lo = std::max(0.0, std::min(schedule.h0, heq.value_or(schedule.h0)));
    const double hi = n == 2 ? height : std::min(height, std::max(schedule.h0, heq.value_or(height)));
    double limit = std::numeric_limits<double>::infinity(), at = lo;
    for (int i = 0; i <= 64; ++i) {
      const State yi{lo + (hi - lo) * i / 64.0, 0.0};
      if (const double l = euler_stability_limit(problem, yi.data()); l < limit) limit = l, at = yi[0];
    }
    const double dt = std::min(fixed, schedule.output_interval);
    if (dt > limit) {
      out.status = IntegrationStatus::failed;
      out.message = euler_refusal("euler is unstable on this scene", dt, limit,
                                  "the smallest 2 Re(-lambda) / |lambda|^2 of the Jacobian over h in [" + fmt(lo) +
                                      ", " + fmt(hi) + "] m, at h = " + fmt(at) + " m",
                                  problem, "", " below " + fmt(limit) + " s");
      finish();
      return;
    }
  }

  const double dt_out = schedule.output_interval;
  const double n_out_real = std::ceil(schedule.t_end / dt_out - 1e-9);
  if (!(n_out_real <= max_schedule_points))
    throw ConfigError("", "schedule.output_interval",
                      "gives " + fmt(n_out_real) + " output points, violates <= " + fmt(max_schedule_points));
  const long n_out = std::max(1L, static_cast<long>(n_out_real));
  out.status = schedule.t_end_is_cap ? IntegrationStatus::time_cap : IntegrationStatus::reached_end;

  auto fail = [&](IntegrationStatus status, const std::string& message) {
    out.status = status;
    out.message = message;
    record(t);
    finish();
  };

  for (long k = 1; k <= n_out; ++k) {
    const double tout = k == n_out ? schedule.t_end : static_cast<double>(k) * dt_out;
    while (t < tout) {
      if (out.stats.steps >= im.options.max_steps)
        return fail(IntegrationStatus::step_limit,
                    me + " reached its step budget (solver.max_steps = " + std::to_string(im.options.max_steps) +
                        ") at t = " + fmt(t) + " s");
      const double t0 = t;
      const State y0 = y;
      if (is_fixed(im.method)) {
        // Equal steps no longer than the requested one, landing on tout.
        const double remaining = tout - t;
        const double n_sub = std::ceil(remaining / fixed - 1e-9);
        const double dt = n_sub <= 1.0 ? remaining : remaining / n_sub;
        if (im.method == StepMethod::euler) {
          const double limit = euler_stability_limit(problem, y.data());
          if (dt > limit)
            return fail(IntegrationStatus::failed, euler_refusal("euler is unstable", dt, limit,
                                                                 "2 Re(-lambda) / |lambda|^2 of the Jacobian at t = " +
                                                                     fmt(t) + " s, h = " + fmt(y[0]) + " m",
                                                                 problem, "about ", ""));
        }
        im.fixed_step(dt, y);
        t = n_sub <= 1.0 ? tout : t + dt;
      } else {
        gsl_odeiv2_driver* d = im.driver.get();
        const double h_before = im.h_next;
        const int st = gsl_odeiv2_evolve_apply(d->e, d->c, d->s, &im.sys, &t, tout, &im.h_next, y.data());
        if (st != GSL_SUCCESS)
          return fail(IntegrationStatus::failed, me + ": gsl_odeiv2_evolve_apply returned " +
                                                     std::string(gsl_strerror(st)) + " at t = " + fmt(t) + " s");
        // GSL keeps the step it cut to land on tout as its suggestion: restore the one before.
        if (t >= tout) im.h_next = std::max(im.h_next, h_before);
      }
      ++out.stats.steps;
      if (!std::isfinite(y[0]) || !std::isfinite(y[1]) || y[0] < -height || y[0] > h_upper)
        return fail(IntegrationStatus::failed, me + " diverged: h = " + fmt(y[0]) + " m at t = " + fmt(t) +
                                                   " s left the physical range [" + fmt(-height) + ", " + fmt(h_upper) +
                                                   "] m (step too large for its stability)");

      // Events: a sign change over the step, located on the step's Hermite interpolant.
      std::array<double, n_events> t_cross{};
      t_cross.fill(std::numeric_limits<double>::infinity());
      bool any = false;
      State f0{}, f1{};
      for (const Event ee : all_events) {
        const auto e = static_cast<std::size_t>(ee);
        if (!ev.watched(ee) || !(ev.g(ee, y0.data()) > 0.0) || ev.g(ee, y.data()) > 0.0) continue;
        if (!any) {
          rhs(problem, y0.data(), f0.data());
          rhs(problem, y.data(), f1.data());
          im.counters.rhs += 2;
          any = true;
        }
        t_cross[e] = find_root([&](double s) { return ev.g(ee, hermite(t0, t, y0, f0, y, f1, s, n).data()); }, t0, t,
                               1e-15 * std::max(t, 1e-300));
      }
      if (!any) continue;
      const double t_full = t_cross[static_cast<std::size_t>(Event::full_immersion)];
      if (t_full < std::numeric_limits<double>::infinity() && !out.t_full_immersion) out.t_full_immersion = t_full;
      // The first crossing that ends the run; on a tie, the first in all_events' order.
      double t_stop = std::numeric_limits<double>::infinity();
      Event stop = Event::settled;
      for (const Event e : all_events)
        if (ev.ends_run(e) && t_cross[static_cast<std::size_t>(e)] < t_stop)
          t_stop = t_cross[static_cast<std::size_t>(e)], stop = e;
      if (!(t_stop < std::numeric_limits<double>::infinity())) continue;
      // The state at the event: one-step methods redo the step to it with their own accuracy;
      // the multistep msbdf (whose history a restart would lose) takes the interpolant.
      if (im.method == StepMethod::gsl_msbdf) {
        y = hermite(t0, t, y0, f0, y, f1, t_stop, n);
      } else {
        y = y0;
        if (t_stop > t0) {
          if (is_fixed(im.method)) {
            im.fixed_step(t_stop - t0, y);
          } else {
            gsl_odeiv2_step* s = im.driver->s;
            gsl_odeiv2_step_reset(s);
            State yerr{};
            const int st = gsl_odeiv2_step_apply(s, t0, t_stop - t0, y.data(), yerr.data(), nullptr, nullptr, &im.sys);
            if (st != GSL_SUCCESS) y = hermite(t0, t, y0, f0, y, f1, t_stop, n);
          }
        }
      }
      t = t_stop;
      ev.mark(stop, t, out);
      record(t);
      finish();
      return;
    }
    record(tout);
  }
  finish();
}

std::unique_ptr<Integrator> make_gsl_rk8pd(const IntegratorOptions& o) {
  return std::make_unique<StepIntegrator>(o, StepMethod::gsl_rk8pd);
}
std::unique_ptr<Integrator> make_gsl_rkf45(const IntegratorOptions& o) {
  return std::make_unique<StepIntegrator>(o, StepMethod::gsl_rkf45);
}
std::unique_ptr<Integrator> make_gsl_msbdf(const IntegratorOptions& o) {
  return std::make_unique<StepIntegrator>(o, StepMethod::gsl_msbdf);
}
std::unique_ptr<Integrator> make_euler(const IntegratorOptions& o) {
  return std::make_unique<StepIntegrator>(o, StepMethod::euler);
}
std::unique_ptr<Integrator> make_rk4(const IntegratorOptions& o) {
  return std::make_unique<StepIntegrator>(o, StepMethod::rk4);
}

}  // namespace liquefy::sinking
