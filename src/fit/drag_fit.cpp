#include "liquefy/fit/drag_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <ctime>
#include <limits>
#include <memory>
#include <numeric>
#include <sstream>

#include <omp.h>

#include "liquefy/core/error.hpp"
#include "liquefy/physics/isostasy.hpp"
#include "liquefy/physics/thresholds.hpp"
#include "liquefy/sinking/sink.hpp"
#include "run_model.hpp"
#include "uncertainty.hpp"

namespace liquefy::fit {

const char* parameter_unit(Parameter p) { return p == Parameter::constant ? "m" : "1"; }

namespace {

// Keyed `name.bounds` or `name.initial`: front ends spell them as their own options (the
// command line's --exponent-range and --exponent for pgv_exponent; io::fit_options).
void check_range(Problems& out, const std::string& name, const ParameterRange& r, double lo, double hi) {
  if (!(r.lower >= lo && r.upper <= hi && r.lower < r.upper))
    out.push_back(
        {"", name + ".bounds",
         "= [" + fmt(r.lower) + ", " + fmt(r.upper) + "] violates " + fmt(lo) + " <= lower < upper <= " + fmt(hi)});
  else if (!(r.initial >= r.lower && r.initial <= r.upper))
    out.push_back({"", name + ".initial",
                   "= " + fmt(r.initial) + " violates " + fmt(r.lower) + " <= initial <= " + fmt(r.upper)});
}

// Cubic Hermite interpolation of h(t) from the recorded (t, h, v) at increasing times `tq`:
// third order in the spacing, so a coarse output grid costs no accuracy.
void interpolate(const sinking::IntegrationResult& r, const std::vector<double>& tq, double h0,
                 std::vector<double>& hq) {
  hq.resize(tq.size());
  std::size_t k = 0;
  const std::size_t n = r.t.size();
  for (std::size_t q = 0; q < tq.size(); ++q) {
    const double t = tq[q];
    if (t <= 0.0 || n == 0) {
      hq[q] = h0;  // at rest before shaking
      continue;
    }
    while (k + 1 < n && r.t[k + 1] < t) ++k;
    if (k + 1 >= n) {
      hq[q] = r.h[n - 1];
      continue;
    }
    const double dt = r.t[k + 1] - r.t[k];
    if (!(dt > 0.0)) {
      hq[q] = r.h[k + 1];
      continue;
    }
    const double s = std::clamp((t - r.t[k]) / dt, 0.0, 1.0);
    const double s2 = s * s, s3 = s2 * s;
    hq[q] = (2 * s3 - 3 * s2 + 1) * r.h[k] + (s3 - 2 * s2 + s) * dt * r.v[k] + (-2 * s3 + 3 * s2) * r.h[k + 1] +
            (s3 - s2) * dt * r.v[k + 1];
  }
}

// At most this many output points per run: with the Hermite interpolation the error on a
// 10 s run is ~ (10 ms)^4 / t_half^4, far below any noise.
constexpr long max_model_points = 1000;

// The leave-one-out refits' step tolerance (see fit_drag).
constexpr double leave_one_out_x_rel_tol = 1e-7;
// The comparison's NLopt check from the Levenberg–Marquardt optimum (see compare_models).
constexpr double check_x_rel_tol = 1e-6;
constexpr double check_f_rel_tol = 1e-9;

using detail::parameters_for;

// The model of each run through the sinking integrator registry, as `sink` integrates it: what
// model_chi answers, and the checks that a run can be fitted (the fit itself evaluates through
// RunModel, run_model.hpp).
class Evaluator {
 public:
  Evaluator(const std::vector<const ReferenceRun*>& runs, sinking::Model model, const sinking::IntegratorOptions& io,
            const DragModel& initial, std::string_view law)
      : runs_(runs), model_(model) {
    for (const auto* run : runs) {
      Slot s;
      const auto& t = run->trajectory.t;
      s.schedule.h0 = run->scene.intruder.initial_depth;
      s.schedule.t_end = t.empty() ? 0.0 : t.back();
      if (!(s.schedule.t_end > 0.0)) throw ConfigError(run->name, "t_s", "has no point after t = 0 s: nothing to fit");
      s.times = model_times(*run, model, law, initial);
      // Under a record the model runs to the law's warped end; a law that never lets the
      // medium flow leaves the model at rest (chi(h0): its misfit says what the law is worth).
      if (s.times.back() > 0.0) s.schedule.t_end = s.times.back();
      s.mobile = s.times.back() > 0.0;
      // The warped times fall between the output points (a sine run's fall on them), so the
      // Hermite interpolation's (dt / t_scale)^4 error shows: 4 x the points make it 256 x
      // smaller (1e-5 -> 1e-7 in chi on a 4 s record's fast start, tests/unit/fit/test_record_fit.cpp).
      const double density = run->record ? 4.0 : 1.0;
      const long positive = static_cast<long>(std::count_if(t.begin(), t.end(), [](double x) { return x > 0.0; }));
      s.schedule.output_interval =
          s.schedule.t_end / (density * static_cast<double>(std::min(positive, max_model_points)));
      const auto p = parameters_for(*run, initial);
      sinking::SinkOptions so;
      so.model = std::string(sinking::model_names.name(model));
      const auto choice = sinking::choose_model(run->scene, physics::Regime::hl, p, s.schedule, so);
      s.integrator = sinking::make_integrator(choice.integrator, io);
      if (std::string why; !s.integrator->supports({model, p}, s.schedule, &why))
        throw ConfigError(run->name, "--model", "= " + so.model + " cannot be integrated on this run: " + why);
      const auto& in = run->scene.intruder;
      s.v_inf = physics::isostatic_volume(in.shape, in.density, physics::effective_density(run->scene.medium));
      s.v0 = physics::immersed_volume(in.shape, s.schedule.h0);
      slots_.push_back(std::move(s));
    }
  }

  // Run i's model times (model_times: under a record, the law's warp, computed once here).
  [[nodiscard]] const std::vector<double>& times(std::size_t i) const { return slots_[i].times; }

  // The model's chi at run i's times.
  const std::vector<double>& chi(std::size_t i, const DragModel& d) {
    auto& s = slots_[i];
    const auto& run = *runs_[i];
    const sinking::SinkingProblem problem{model_, parameters_for(run, d)};
    if (s.mobile) {
      s.integrator->integrate(problem, s.schedule, s.result);
      if (!sinking::is_success(s.result.status))
        throw NumericalError(std::string(s.integrator->name()), "integrate",
                             std::string(sinking::status_names.name(s.result.status)), s.result.t_reached,
                             s.result.message + " (run " + run.name + ", C = " + fmt(d.constant) + " m)");
    } else {
      s.result = {};
    }
    interpolate(s.result, s.times, s.schedule.h0, s.h);
    s.chi.resize(s.h.size());
    const auto& shape = run.scene.intruder.shape;
    for (std::size_t q = 0; q < s.h.size(); ++q)
      s.chi[q] = physics::normalized_emerged_volume(shape, s.v_inf, s.v0, s.h[q]);
    return s.chi;
  }

 private:
  struct Slot {
    sinking::Schedule schedule;
    std::unique_ptr<sinking::Integrator> integrator;
    sinking::IntegrationResult result;
    std::vector<double> h, chi;
    std::vector<double> times;  // model times at the run's times (model_times)
    bool mobile = true;         // the model moves at all (false: a law that kept the medium rigid)
    double v_inf = 0.0, v0 = 0.0;
  };
  std::vector<const ReferenceRun*> runs_;
  sinking::Model model_;
  std::vector<Slot> slots_;
};

// The runs a fit sees, each through its RunModel (run_model.hpp: one reference solve per depth
// factor for the rescaled models, sensitivities for the inertial one). The RunModels live in a
// pool shared by the fit, its leave-one-out refits and the held-out checks, so a refit that
// starts at the full fit's optimum reuses the solves already made.
class Models {
 public:
  Models(std::vector<detail::RunModel*> models, std::vector<const ReferenceRun*> runs)
      : models_(std::move(models)), runs_(std::move(runs)) {}
  [[nodiscard]] std::size_t size() const { return runs_.size(); }
  [[nodiscard]] const ReferenceRun& run(std::size_t i) const { return *runs_[i]; }
  [[nodiscard]] long points() const {
    long n = 0;
    for (const auto* r : runs_) n += static_cast<long>(r->trajectory.t.size());
    return n;
  }
  const detail::Response& at(std::size_t i, const DragModel& d, unsigned derivatives) {
    return models_[i]->at(d, derivatives);
  }
  double mean_square(std::size_t i, const DragModel& d) {
    const auto& m = at(i, d, 0u).chi;
    const auto& data = runs_[i]->trajectory.chi;
    double sum = 0.0;
    for (std::size_t q = 0; q < m.size(); ++q) sum += (m[q] - data[q]) * (m[q] - data[q]);
    return sum / static_cast<double>(m.size());
  }

 private:
  std::vector<detail::RunModel*> models_;
  std::vector<const ReferenceRun*> runs_;
};

// One RunModel per run, after the registry's checks (a span to fit, a model that can integrate
// each run: the Evaluator's constructor says why not).
struct Pool {
  std::vector<detail::RunModel> models;
  Pool(const std::vector<ReferenceRun>& runs, const FitOptions& o, const DragModel& initial) {
    std::vector<const ReferenceRun*> all;
    for (const auto& r : runs) all.push_back(&r);
    const Evaluator check(all, o.model, o.integrator, initial, o.record_law);
    models.reserve(runs.size());
    for (std::size_t i = 0; i < runs.size(); ++i) models.emplace_back(runs[i], o.model, o.integrator, check.times(i));
  }
  // The runs `which` (indices), as a fit sees them.
  Models view(const std::vector<ReferenceRun>& runs, const std::vector<std::size_t>& which) {
    std::vector<detail::RunModel*> m;
    std::vector<const ReferenceRun*> r;
    for (auto i : which) m.push_back(&models[i]), r.push_back(&runs[i]);
    return {std::move(m), std::move(r)};
  }
  [[nodiscard]] long solves() const {
    long n = 0;
    for (const auto& m : models) n += m.solves();
    return n;
  }
};

// The free parameters of the options and the mapping x <-> each run's DragModel:
// x = [C, n?, shared factor?] then, with depth_factor_per_run, one factor per run [f_1..f_R].
struct Layout {
  std::vector<Parameter> free;  // the shared parameters, x[0 .. free.size())
  std::size_t per_run = 0;      // R per-run factors after them (0: none)
  DragModel base;

  Layout(const FitOptions& o, std::size_t runs) {
    free.push_back(Parameter::constant);
    if (o.fit_exponent) free.push_back(Parameter::pgv_exponent);
    if (o.fit_depth_factor) free.push_back(Parameter::final_depth_factor);
    if (o.depth_factor_per_run) per_run = runs;
    base = {o.constant.initial, o.pgv_exponent.initial, o.pgv_reference, o.final_depth_factor.initial};
  }
  // Only run-level factors, the shared values held at `held` (the held-out run of the
  // leave-one-out: its own plateau fitted, its time scale predicted).
  static Layout factors_only(const DragModel& held, std::size_t runs) {
    Layout l;
    l.base = held;
    l.per_run = runs;
    return l;
  }
  [[nodiscard]] std::size_t size() const { return free.size() + per_run; }
  // The derivatives a Jacobian needs (run_model.hpp's bits).
  [[nodiscard]] unsigned derivatives() const {
    unsigned m = per_run ? detail::d_factor : 0u;
    for (auto p : free) m |= derivative_of(p);
    return m;
  }
  static unsigned derivative_of(Parameter p) {
    return p == Parameter::constant       ? detail::d_constant
           : p == Parameter::pgv_exponent ? detail::d_exponent
                                          : detail::d_factor;
  }
  // Run i's d chi / d x_j at its point q, from its Response (0 where x_j is another run's factor).
  [[nodiscard]] double column(const detail::Response& r, std::size_t j, std::size_t i, std::size_t q) const {
    if (j < free.size()) {
      const auto p = free[j];
      return r.d[p == Parameter::constant ? 0 : p == Parameter::pgv_exponent ? 1 : 2][q];
    }
    return j - free.size() == i ? r.d[2][q] : 0.0;
  }
  [[nodiscard]] bool is_factor_of_run(std::size_t j) const { return j >= free.size(); }
  // Whether x[j] changes run i's model (a per-run factor changes only its run's).
  [[nodiscard]] bool affects(std::size_t j, std::size_t i) const { return j < free.size() || j - free.size() == i; }
  // The shared values (per-run factors not applied).
  [[nodiscard]] DragModel drag(std::span<const double> x) const {
    DragModel d = base;
    for (std::size_t j = 0; j < free.size(); ++j) field(d, free[j]) = x[j];
    return d;
  }
  // Run i's model.
  [[nodiscard]] DragModel drag(std::span<const double> x, std::size_t i) const {
    DragModel d = drag(x);
    if (per_run) d.final_depth_factor = x[free.size() + i];
    return d;
  }
  // x from shared values and (per-run layouts) the runs' factors.
  [[nodiscard]] std::vector<double> point(const DragModel& shared, const std::vector<double>& factors) const {
    std::vector<double> x;
    DragModel d = shared;
    for (auto p : free) x.push_back(field(d, p));
    for (std::size_t i = 0; i < per_run; ++i) x.push_back(i < factors.size() ? factors[i] : shared.final_depth_factor);
    return x;
  }
  [[nodiscard]] const ParameterRange& range(const FitOptions& o, std::size_t j) const {
    return j < free.size() ? range(o, free[j]) : o.final_depth_factor;
  }
  static double& field(DragModel& d, Parameter p) {
    switch (p) {
      case Parameter::constant: return d.constant;
      case Parameter::pgv_exponent: return d.pgv_exponent;
      case Parameter::final_depth_factor: return d.final_depth_factor;
    }
    return d.constant;
  }
  static const ParameterRange& range(const FitOptions& o, Parameter p) {
    switch (p) {
      case Parameter::constant: return o.constant;
      case Parameter::pgv_exponent: return o.pgv_exponent;
      case Parameter::final_depth_factor: return o.final_depth_factor;
    }
    return o.constant;
  }

 private:
  Layout() = default;
};

// body(i) for every run i, side by side on `threads` threads (0: all cores). Each run's model
// (its RunModel, its rows of the residuals) is touched by one thread only, so the result does
// not depend on the count. The first exception a run throws is rethrown once all are done.
template <class Body>
void for_each_run(std::size_t runs, int threads, const Body& body) {
  const int n = threads > 0 ? threads : omp_get_num_procs();
  if (n <= 1 || runs <= 1) {
    for (std::size_t i = 0; i < runs; ++i) body(i);
    return;
  }
  std::exception_ptr error;
#pragma omp parallel for schedule(dynamic) num_threads(n)
  for (std::size_t i = 0; i < runs; ++i) {
    try {
      body(i);
    } catch (...) {
#pragma omp critical(liquefy_fit_error)
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
}

// The objective: sum over runs of the mean squared misfit, each run with its own model (summed
// in run order whatever the threads).
double objective(Models& ev, const Layout& layout, std::span<const double> x, int threads) {
  std::vector<double> per_run(ev.size());
  for_each_run(ev.size(), threads, [&](std::size_t i) { per_run[i] = ev.mean_square(i, layout.drag(x, i)); });
  double f = 0.0;
  for (double v : per_run) f += v;
  return f;
}

// The same objective as least squares: r = (chi_model - chi) / sqrt(N_r), so sum r^2 is it, and
// the exact Jacobian of r from each run's derivatives, stored in blocks' layout: per row the
// shared parameters' columns, then (a factor per run) the row's own run's factor.
JacobianBlocks jacobian_blocks(Models& ev, const Layout& layout) {
  JacobianBlocks b{layout.free.size(), layout.per_run > 0, {}};
  for (std::size_t i = 0; i < ev.size(); ++i) b.rows.push_back(ev.run(i).trajectory.chi.size());
  return b;
}

void residuals(Models& ev, const Layout& layout, std::span<const double> x, std::span<double> r, std::span<double> jac,
               int threads) {
  const std::size_t shared = layout.free.size(), width = shared + (layout.per_run ? 1 : 0);
  const unsigned mask = jac.empty() ? 0u : layout.derivatives();
  std::vector<std::size_t> first_row(ev.size() + 1, 0);
  for (std::size_t i = 0; i < ev.size(); ++i) first_row[i + 1] = first_row[i] + ev.run(i).trajectory.chi.size();
  for_each_run(ev.size(), threads, [&](std::size_t i) {
    const auto& resp = ev.at(i, layout.drag(x, i), mask);
    const auto& data = ev.run(i).trajectory.chi;
    const double w = 1.0 / std::sqrt(static_cast<double>(data.size()));
    for (std::size_t q = 0, row = first_row[i]; q < data.size(); ++q, ++row) {
      r[row] = w * (resp.chi[q] - data[q]);
      if (jac.empty()) continue;
      for (std::size_t j = 0; j < shared; ++j) jac[row * width + j] = w * layout.column(resp, j, i, q);
      if (layout.per_run) jac[row * width + shared] = w * resp.d[2][q];
    }
  });
}

// `cold_start`: x0 is a cold start (the options' initial values), not an optimum nearby.
OptimizeResult optimize(Models& ev, const Layout& layout, const FitOptions& o, const std::vector<double>& x0,
                        const std::string& stage, bool cold_start = false) {
  std::vector<double> lo, hi, step;
  for (std::size_t j = 0; j < layout.size(); ++j) {
    const auto& r = layout.range(o, j);
    lo.push_back(r.lower);
    hi.push_back(r.upper);
    // A tenth of the value (C spans decades) but within the box.
    step.push_back(std::min(o.initial_step_fraction * std::max(std::abs(x0[j]), 1e-3), 0.25 * (r.upper - r.lower)));
  }
  auto report = [&](int evaluations, double best) {
    if (o.progress) o.progress(FitProgress{stage, evaluations, best, static_cast<int>(ev.size())});
  };
  if (o.method == FitMethod::lm) {
    auto solve = [&](const Layout& l, const std::vector<double>& start, const std::vector<double>& l_lo,
                     const std::vector<double>& l_hi) {
      return least_squares([&](std::span<const double> x, std::span<double> r,
                               std::span<double> jac) { residuals(ev, l, x, r, jac, o.threads); },
                           static_cast<std::size_t>(ev.points()), start, l_lo, l_hi, o.least_squares, report,
                           jacobian_blocks(ev, l));
    };
    if (!cold_start || !layout.per_run || layout.free.empty()) return solve(layout, x0, lo, hi);
    // A factor per run from a cold start: first each run's factor with C (and n) held, then all
    // together. Jointly from factors far from the runs' plateaus, the first steps can shrink C
    // until every run sits at its plateau at once, where d chi / dC vanishes and the solver
    // stops, C at its bound; with the plateaus fitted first, only the time scale is left.
    const std::size_t nf = layout.free.size();
    const Layout own = Layout::factors_only(layout.drag(x0), layout.per_run);
    const auto pre = solve(own, std::vector<double>(x0.begin() + static_cast<std::ptrdiff_t>(nf), x0.end()),
                           std::vector<double>(lo.begin() + static_cast<std::ptrdiff_t>(nf), lo.end()),
                           std::vector<double>(hi.begin() + static_cast<std::ptrdiff_t>(nf), hi.end()));
    std::vector<double> start(x0.begin(), x0.begin() + static_cast<std::ptrdiff_t>(nf));
    start.insert(start.end(), pre.x.begin(), pre.x.end());
    auto out = solve(layout, start, lo, hi);
    out.evaluations += pre.evaluations;
    out.iterations += pre.iterations;
    return out;
  }
  int evaluations = 0;
  double best = std::numeric_limits<double>::infinity();
  return minimize(
      [&](std::span<const double> x) {
        const double f = objective(ev, layout, x, o.threads);
        ++evaluations;
        if (f < best) best = f;
        // Every 50th: a terminal line need not redraw faster than that.
        if (evaluations % 50 == 0) report(evaluations, best);
        return f;
      },
      x0, lo, hi, step, o.optimizer);
}

// The leave-one-out by the profile of C (variable projection). Where C is the only shared
// parameter, the fit without run q is the root of G_q(C) = sum over r != q of g_r(C), with
// g_r(C) the derivative in C of run r's mean squared misfit at that run's own best factor for
// this C. (At that factor its own derivative vanishes, so g_r is the partial derivative in C
// there: the envelope theorem.) No g_r depends on which run is left out, so one profile
// serves every refit: g_r at the Chebyshev points of a bracket around the fit's C (a factor
// fit at each, started from its neighbour's), interpolated, and each G_q's root found on the
// interpolants. A full refit per run moves all R - 1 factors at every step instead: on the
// 27-run ensemble 778 evaluations of 26 runs, against 16 points x about 12 evaluations of one
// run. g_r is smooth in C while its factor stays inside the bounds; 16 points over +-30 % of C
// put each root within 4e-9 of a fit of the other runs from a cold start
// (Fit.ProfileLeaveOneOutEqualsFitsWithoutEachRun), and 32 points print the ensemble's C's
// as 16 do. Those refits stopped up to 1.3e-5 of C short, in a valley flat along C. Nothing when
// a factor reaches a bound, its fit or a solve fails, or a root is not inside the bracket;
// nor is it tried when a run's factor is not identifiable: the caller then refits.
constexpr int profile_points = 16;
constexpr double profile_half_width = 0.3;  // of C

struct Profile {
  std::vector<double> constants;  // per run: C fitted without it
  int evaluations = 0;            // of one run's model: the factor fits and g at the profile's points
};

std::optional<Profile> profile_leave_one_out(Pool& pool, const std::vector<ReferenceRun>& runs, const Layout& layout,
                                             const FitOptions& o, const DragModel& fitted,
                                             const std::vector<double>& factors) {
  const std::size_t nruns = runs.size();
  const double lo = std::max(o.constant.lower, fitted.constant * (1.0 - profile_half_width));
  const double hi = std::min(o.constant.upper, fitted.constant * (1.0 + profile_half_width));
  if (!(lo < fitted.constant && fitted.constant < hi)) return std::nullopt;
  const double mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
  constexpr int K = profile_points;
  std::array<double, K> node{};  // C at x_k = cos(pi (k + 1/2) / K): descending
  for (int k = 0; k < K; ++k) node[k] = mid + half * std::cos(pi * (k + 0.5) / K);
  int nearest = 0;
  for (int k = 1; k < K; ++k)
    if (std::abs(node[k] - fitted.constant) < std::abs(node[nearest] - fitted.constant)) nearest = k;

  std::vector<std::array<double, K>> g(nruns);
  std::vector<int> evaluations(nruns, 0);
  std::vector<char> ok(nruns, 1);
  FitOptions inner = o;
  inner.progress = nullptr;  // called from the runs' threads: not safe for a caller's callback
  inner.threads = 1;
  // A factor at its bound (as the fit's notes judge it) has a constrained gradient, which the
  // correction below would take for the fit's leftover.
  const auto& fr = o.final_depth_factor;
  auto near_bound = [&](double f) {
    const double tol = 1e-6 * (fr.upper - fr.lower);
    return f <= fr.lower + tol || f >= fr.upper - tol;
  };
  if (layout.per_run)
    for (double f : factors)
      if (near_bound(f)) return std::nullopt;
  // A solve that fails at a point far from the fit's C (+-30 %) is no reason to fail the
  // leave-one-out: the refits, which stay near the optimum, take over.
  try {
    for_each_run(nruns, o.threads, [&](std::size_t r) {
      Models one = pool.view(runs, {r});
      const auto& data = runs[r].trajectory.chi;
      auto at = [&](int k, double& start) {
        DragModel d = fitted;
        d.constant = node[k];
        if (layout.per_run) {
          const auto f = optimize(one, Layout::factors_only(d, 1), inner, {start}, "leave-one-out profile");
          evaluations[r] += f.evaluations;
          if (f.status != OptimizeStatus::converged || near_bound(f.x[0])) ok[r] = 0;
          d.final_depth_factor = start = f.x[0];
        }
        // d/dC of the misfit at (C, f), less what the factor fit left of the factor's own
        // gradient, carried over to C: the profile's derivative at the factor one Gauss-Newton
        // step on, where the factor's gradient vanishes to first order. The factor fit's stop
        // (a step of 1e-10 of it) otherwise leaves noise in g that the interpolation spreads.
        const auto& resp = one.at(0, d, detail::d_constant | (layout.per_run ? detail::d_factor : 0u));
        ++evaluations[r];
        double gc = 0.0, gf = 0.0, hcf = 0.0, hff = 0.0;
        for (std::size_t q = 0; q < data.size(); ++q) {
          const double res = resp.chi[q] - data[q], jc = resp.d[0][q];
          gc += res * jc;
          if (!layout.per_run) continue;
          const double jf = resp.d[2][q];
          gf += res * jf, hcf += jc * jf, hff += jf * jf;
        }
        if (hff > 0.0) gc -= hcf / hff * gf;
        g[r][static_cast<std::size_t>(k)] = 2.0 * gc / static_cast<double>(data.size());
      };
      // From the point nearest the fit's C outwards, each factor fit from its neighbour's factor.
      double start = factors[r];
      for (int k = nearest; k >= 0 && ok[r]; --k) at(k, start);
      start = factors[r];
      for (int k = nearest + 1; k < K && ok[r]; ++k) at(k, start);
    });
  } catch (const NumericalError&) {
    return std::nullopt;
  }
  Profile out;
  for (std::size_t r = 0; r < nruns; ++r) {
    if (!ok[r]) return std::nullopt;
    out.evaluations += evaluations[r];
  }
  // Chebyshev coefficients of each g_r (c_0 halved), and of their sum.
  std::vector<std::array<double, K>> c(nruns);
  std::array<double, K> total{};
  for (std::size_t r = 0; r < nruns; ++r)
    for (int j = 0; j < K; ++j) {
      double v = 0.0;
      for (int k = 0; k < K; ++k) v += g[r][static_cast<std::size_t>(k)] * std::cos(pi * j * (k + 0.5) / K);
      c[r][static_cast<std::size_t>(j)] = (j ? 2.0 : 1.0) * v / K;
      total[static_cast<std::size_t>(j)] += c[r][static_cast<std::size_t>(j)];
    }
  for (std::size_t q = 0; q < nruns; ++q) {
    std::array<double, K> cq{};
    for (std::size_t j = 0; j < K; ++j) cq[j] = total[j] - c[q][j];
    auto value = [&](double x) {  // Clenshaw
      double b1 = 0.0, b2 = 0.0;
      for (int j = K - 1; j >= 1; --j) {
        const double b0 = 2.0 * x * b1 - b2 + cq[static_cast<std::size_t>(j)];
        b2 = b1, b1 = b0;
      }
      return x * b1 - b2 + cq[0];
    };
    // The misfit's derivative goes from negative to positive through the optimum.
    double a = -1.0, b = 1.0;
    if (!(value(a) < 0.0 && value(b) > 0.0)) return std::nullopt;
    for (int it = 0; it < 200 && b - a > 1e-15; ++it) {
      const double m = 0.5 * (a + b);
      (value(m) < 0.0 ? a : b) = m;
    }
    out.constants.push_back(mid + half * 0.5 * (a + b));
  }
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void check_runs(const std::vector<ReferenceRun>& runs) {
  if (runs.empty()) throw ConfigError("", "runs", "is empty: give at least one H.L. reference run");
  for (const auto& r : runs) {
    const auto& t = r.trajectory;
    if (t.chi.size() != t.t.size() || t.t.empty())
      throw ConfigError(r.name, "chi",
                        "needs one value per time (" + std::to_string(t.t.size()) + " times, " +
                            std::to_string(t.chi.size()) + " values)");
    if (!r.scene.shaking) throw ConfigError(r.name, "shaking", "is missing: the run's scene needs its shaking");
    for (std::size_t i = 0; i < t.t.size(); ++i)
      if (!std::isfinite(t.t[i]) || !std::isfinite(t.chi[i]) || (i && !(t.t[i] > t.t[i - 1])))
        throw ConfigError(
            r.name, "t_s",
            "row " + std::to_string(i + 1) + ": times must be finite and strictly increasing, chi finite");
  }
}

}  // namespace

physics::Scene run_scene(const physics::Scene& base, const analysis::Trajectory& t) {
  // The header is typed and range-checked by io's reader (run_header.hpp); here what the
  // scene needs of it, and the checks that depend on the scene (PGV > 0, h0 within the intruder).
  namespace k = analysis::header_key;
  const analysis::RunHeader& h = t.header;
  const std::string need = "needed to rebuild the run's scene";
  std::vector<ConfigProblem> problems;
  if (!h.pgv)
    problems.push_back(h.missing(k::pgv, "PGV > 0 m/s, " + need));
  else if (!(*h.pgv > 0.0))
    problems.push_back(
        {h.where(k::pgv), k::pgv,
         "= " + fmt(*h.pgv) + " violates 0 < " + k::pgv + ": a run without shaking cannot calibrate a drag"});
  if (!h.frequency && !h.gamma)
    problems.push_back(
        {t.source, k::frequency, "is missing, and so is shaking.gamma: one gives the shaking's frequency"});
  if (!h.porosity) problems.push_back(h.missing(k::porosity, "0 < porosity < 1, " + need));
  if (!h.h0) problems.push_back(h.missing(k::h0, "m, " + need));
  const double height = physics::shape_height(base.intruder.shape);
  if (h.h0 && !(*h.h0 > -1e-12 && *h.h0 < height * (1.0 + 1e-12)))
    problems.push_back({h.where(k::h0), k::h0,
                        "= " + fmt(*h.h0) + " violates 0 <= " + k::h0 + " <= " + fmt(height) +
                            " (the intruder's height): it is not immersed in this scene's bed"});
  if (!problems.empty()) throw ConfigError(std::move(problems));
  physics::Scene s = base;
  const double pgv = *h.pgv;
  const double f =
      h.frequency ? *h.frequency : *h.gamma * standard_gravity / (2.0 * pi * pgv);  // PGA = Gamma g = PGV omega
  s.medium.porosity = *h.porosity;
  s.shaking = physics::Shaking{pgv / (2.0 * pi * f), f, std::nullopt};
  s.intruder.initial_depth = std::clamp(*h.h0, 0.0, height);
  return s;
}

ReferenceRun make_reference_run(const physics::Scene& base, analysis::Trajectory trajectory,
                                std::optional<double> t_half, std::optional<motion::GroundMotion> record) {
  ReferenceRun r;
  r.name = trajectory.source;
  r.scene = run_scene(base, trajectory);
  r.trajectory = std::move(trajectory);
  r.t_half = t_half;
  r.record = std::move(record);
  return r;
}

std::vector<double> model_times(const ReferenceRun& run, sinking::Model model, std::string_view law,
                                const DragModel& drag) {
  if (!run.record) return run.trajectory.t;
  if (model == sinking::Model::inertial)
    throw ConfigError(run.name, "model",
                      "= inertial cannot fit this run: it was driven by a record, and under a record law only the "
                      "overdamped and linear models are fitted (their drag only sets the time scale, so the law's "
                      "mobility is a time warp; the inertial model's would need a solve per stretch): give "
                      "model overdamped or linear");
  const auto& s = run.scene;
  const auto th = physics::compute_thresholds(s.medium, s.intruder.shape, s.intruder.density, s.intruder.initial_depth);
  physics::DragLaw d = s.drag;
  d.constant = drag.constant;
  d.pgv_exponent = drag.pgv_exponent;
  d.pgv_reference = drag.pgv_reference;
  const auto mob = motion::record_mobility(law, *run.record, {th.gamma_hl, d});
  return physics::mobile_times(mob, run.trajectory.t);
}

std::vector<double> model_chi(const ReferenceRun& run, const DragModel& drag, sinking::Model model,
                              const sinking::IntegratorOptions& integrator, std::string_view law) {
  Evaluator ev({&run}, model, integrator, drag, law);
  return ev.chi(0, drag);
}

ModelResponse model_response(const ReferenceRun& run, const DragModel& drag, sinking::Model model,
                             const DragModel& reference, const sinking::IntegratorOptions& integrator,
                             std::string_view law) {
  const Evaluator check({&run}, model, integrator, reference, law);
  detail::RunModel m(run, model, integrator, check.times(0));
  const unsigned all = detail::d_constant | detail::d_exponent | detail::d_factor;
  m.at(reference, all);
  const auto& r = m.at(drag, all);
  return {r.chi, r.d[0], r.d[1], r.d[2], m.solves()};
}

Problems FitOptions::problems() const {
  Problems out = optimizer.problems();
  for (auto& p : prefixed(integrator.problems(), "integrator.")) out.push_back(std::move(p));
  check_range(out, "constant", constant, 1e-9, 1e6);
  check_range(out, "pgv_exponent", pgv_exponent, 1e-3, 5.0);
  check_range(out, "final_depth_factor", final_depth_factor, 0.01, 10.0);
  if (!initial_run_factors.empty() && !depth_factor_per_run)
    out.push_back({"", "initial_run_factors", "= [...] violates: only with depth_factor_per_run"});
  if (!(initial_step_fraction > 0.0 && initial_step_fraction <= 1.0))
    out.push_back(
        {"", "initial_step_fraction", "= " + fmt(initial_step_fraction) + " violates 0 < initial_step_fraction <= 1"});
  if (!(pgv_reference > 0.0 && std::isfinite(pgv_reference)))
    out.push_back({"", "pgv_reference", "= " + fmt(pgv_reference) + " violates pgv_reference > 0"});
  if (depth_factor_per_run && fit_depth_factor)
    out.push_back({"", "depth_factor_per_run",
                   "= true violates: exclusive with fit_depth_factor (one shared factor or one per run)"});
  for (auto& p : prefixed(least_squares.problems(), "least_squares.")) out.push_back(std::move(p));
  if (threads < 0) out.push_back({"", "threads", "= " + std::to_string(threads) + " violates threads >= 0"});
  if (!motion::find_record_law(record_law))
    out.push_back(
        {"", "record_law", "= '" + record_law + "' is not a record law: one of " + motion::record_law_choices()});
  return out;
}

const ParameterEstimate* FitResult::estimate(Parameter p) const {
  for (const auto& e : parameters)
    if (e.parameter == p) return &e;
  return nullptr;
}

namespace {

// What makes a fit weak (issue: "fit overclaims on thin data"). Half or more of the runs:
// - shorter than two half-lives of the fitted law: such a run ends before chi has covered
//   three quarters of its way, and its curve bends too little to tell the time scale from
//   the plateau (the paper's half-life procedure needs a 3 s straight stretch of ln H);
constexpr double weak_short_fraction = 0.5;
constexpr double weak_min_half_lives = 2.0;
// - with chi dropping less than this by the end: such a run shows the start of the sinking,
//   whose slope C and the run's depth share, not the time scale alone;
constexpr double weak_chi_drop = 0.2;
// and a leave-one-out spread of C above this fraction of C: the runs disagree on C.
constexpr double weak_loo_spread = 0.25;

std::vector<std::string> weak_reasons(const std::vector<ReferenceRun>& runs, const FitResult& res) {
  std::vector<std::string> out;
  std::vector<std::string> short_runs, flat_runs;
  for (const auto& r : runs) {
    const auto& t = r.trajectory;
    const double t_half = detail::time_scale(res.drag, r.scene.shaking->pgv());
    if (t.t.back() - std::max(t.t.front(), 0.0) < weak_min_half_lives * t_half) short_runs.push_back(r.name);
    if (1.0 - t.chi.back() < weak_chi_drop) flat_runs.push_back(r.name);
  }
  const double n = static_cast<double>(runs.size());
  auto list = [](const std::vector<std::string>& v) {
    std::string s;
    for (std::size_t i = 0; i < v.size() && i < 3; ++i) s += (i ? ", " : "") + v[i];
    return v.size() > 3 ? s + ", ..." : s;
  };
  if (static_cast<double>(short_runs.size()) >= weak_short_fraction * n)
    out.push_back("runs too short: " + std::to_string(short_runs.size()) + " of " + std::to_string(runs.size()) +
                  " last less than " + fmt(weak_min_half_lives, 2) + " half-lives of the fitted law (" +
                  list(short_runs) + ")");
  if (static_cast<double>(flat_runs.size()) >= weak_short_fraction * n)
    out.push_back("chi drop small: " + std::to_string(flat_runs.size()) + " of " + std::to_string(runs.size()) +
                  " run(s) end with chi above " + fmt(1.0 - weak_chi_drop, 3) + " (" + list(flat_runs) + ")");
  if (runs.size() < 2) out.push_back("one run: no leave-one-out check of C");
  if (!res.leave_one_out.empty()) {
    double lo = res.leave_one_out.front().constant, hi = lo;
    for (const auto& l : res.leave_one_out) lo = std::min(lo, l.constant), hi = std::max(hi, l.constant);
    const double spread = (hi - lo) / res.drag.constant;
    if (spread > weak_loo_spread)
      out.push_back("leave-one-out spread of C " + fmt(100.0 * spread, 3) + " % > " + fmt(100.0 * weak_loo_spread, 3) +
                    " %");
  }
  std::vector<std::string> unidentified;
  for (const auto& e : res.parameters)
    if (e.fitted && !e.identifiable) unidentified.emplace_back(parameter_names.name(e.parameter));
  if (const auto* c = res.estimate(Parameter::constant); c && c->fitted && c->identifiable && !c->se)
    unidentified.emplace_back("constant (no standard error)");
  long factors = 0;
  if (res.depth_factor_per_run)
    for (const auto& r : res.runs) factors += r.final_depth_factor_se ? 0 : 1;
  if (factors) unidentified.push_back(std::to_string(factors) + " run factor(s)");
  if (!unidentified.empty()) {
    std::string s;
    for (const auto& u : unidentified) s += (s.empty() ? "" : ", ") + u;
    out.push_back("not identifiable: " + s);
  }
  return out;
}

}  // namespace

FitResult fit_drag(const std::vector<ReferenceRun>& runs, const FitOptions& o) {
  if (auto ps = o.problems(); !ps.empty()) {
    throw ConfigError(prefixed(std::move(ps), "fit."));
  }
  check_runs(runs);
  const long record_runs = std::count_if(runs.begin(), runs.end(), [](const ReferenceRun& r) { return r.record; });
  if (record_runs && o.fit_exponent && motion::find_record_law(o.record_law)->uses_exponent)
    throw ConfigError("", "fit_exponent",
                      "= true cannot be fitted with record-driven runs under record law " + o.record_law +
                          ": its mobility depends on n, which is held at its start value there (give n with the "
                          "exponent's start value, or use a law without n: " +
                          motion::record_law_choices() + ")");
  const Layout layout(o, runs.size());
  Pool pool(runs, o, layout.base);
  std::vector<std::size_t> all(runs.size());
  std::iota(all.begin(), all.end(), std::size_t{0});
  Models ev = pool.view(runs, all);

  FitResult res;
  res.model = o.model;
  res.method = o.method;
  res.depth_factor_per_run = o.depth_factor_per_run;
  res.record_runs = static_cast<int>(record_runs);
  if (record_runs) res.record_law = o.record_law;
  res.optimizer = optimize(ev, layout, o, layout.point(layout.base, o.initial_run_factors), "fit", true);
  const auto& x = res.optimizer.x;
  res.drag = layout.drag(x);
  res.free_parameters = static_cast<int>(layout.size());
  std::vector<double> factors;  // each run's factor (the shared one without per-run factors)
  for (std::size_t i = 0; i < runs.size(); ++i) factors.push_back(layout.drag(x, i).final_depth_factor);
  // One number for `sink --calibration` and the brief: the median resists a run that levels
  // off far from the others.
  if (layout.per_run) res.drag.final_depth_factor = median(factors);

  // Residuals and the exact Jacobian at the optimum: per-run fits, RSS, AIC, standard errors.
  const std::size_t k = layout.size();
  const unsigned mask = layout.derivatives();
  std::vector<double> scale(k);
  for (std::size_t j = 0; j < k; ++j) scale[j] = std::max(std::abs(x[j]), 1e-6);
  detail::NormalMatrices normal(std::move(scale));
  std::vector<std::size_t> cols;  // the columns a run's rows touch: the shared ones, its own factor
  std::vector<double> values;
  for (std::size_t i = 0; i < ev.size(); ++i) {
    const auto& run = ev.run(i);
    const auto& resp = ev.at(i, layout.drag(x, i), mask);
    const auto& m = resp.chi;
    RunFit rf;
    rf.name = run.name;
    rf.pgv = run.scene.shaking->pgv();
    rf.points = static_cast<long>(m.size());
    rf.final_depth_factor = factors[i];
    rf.t = run.trajectory.t;
    rf.chi = run.trajectory.chi;
    rf.chi_model = m;
    cols.clear();
    for (std::size_t j = 0; j < k; ++j)
      if (layout.affects(j, i)) cols.push_back(j);
    values.resize(cols.size());
    const double weight = 1.0 / static_cast<double>(m.size());
    double sum = 0.0;
    const std::size_t w = cols.size();
    for (std::size_t q = 0; q < m.size(); ++q) {
      const double r = m[q] - rf.chi[q];
      sum += r * r;
      for (std::size_t c = 0; c < w; ++c) values[c] = layout.column(resp, cols[c], i, q);
      normal.add_row(cols, values, weight);
    }
    res.points += static_cast<long>(m.size());
    rf.rms_misfit = std::sqrt(sum / static_cast<double>(m.size()));
    res.rss += sum;
    res.objective += sum / static_cast<double>(m.size());
    res.runs.push_back(std::move(rf));
  }
  res.rms_misfit = std::sqrt(res.objective / static_cast<double>(runs.size()));
  // A perfect fit (RSS = 0) would make ln(RSS/n) -inf: floor it at rounding level.
  const double n = static_cast<double>(res.points);
  res.aic = n * std::log(std::max(res.rss / n, 1e-300)) + 2.0 * res.free_parameters;

  // Gauss-Newton standard errors on the exact Jacobian (forward sensitivities, run_model.hpp),
  // over all parameters (per-run factors included: they are correlated with C through the
  // runs they share it with).
  std::optional<detail::Uncertainty> u;
  if (res.points > res.free_parameters)
    u = detail::gauss_newton(normal, res.rss / (n - res.free_parameters));
  else
    res.notes.push_back("no standard errors: " + std::to_string(res.points) + " points for " +
                        std::to_string(res.free_parameters) + " parameters");

  auto at_bound = [&](const ParameterRange& r, double v) {
    const double tol = 1e-6 * (r.upper - r.lower);
    return v <= r.lower + tol || v >= r.upper - tol;
  };
  for (auto p : {Parameter::constant, Parameter::pgv_exponent, Parameter::final_depth_factor}) {
    ParameterEstimate e;
    e.parameter = p;
    DragModel d = res.drag;
    e.value = Layout::field(d, p);
    const auto it = std::find(layout.free.begin(), layout.free.end(), p);
    e.fitted = it != layout.free.end();
    if (e.fitted && u) {
      const auto j = static_cast<std::size_t>(it - layout.free.begin());
      e.se = u->se[j];
      e.identifiable = u->identifiable[j];
      if (!e.identifiable)
        res.notes.push_back(std::string(parameter_names.name(p)) +
                            " is not identifiable from these runs (J^T J is singular along it)" +
                            (p == Parameter::pgv_exponent ? ": n needs runs at two PGVs or more" : ""));
      const auto& r = Layout::range(o, p);
      if (at_bound(r, e.value))
        res.notes.push_back(std::string(parameter_names.name(p)) + " = " + fmt(e.value) + " is at a bound of [" +
                            fmt(r.lower) + ", " + fmt(r.upper) + "]: widen the bounds, the optimum may lie beyond");
    }
    res.parameters.push_back(e);
  }
  for (std::size_t i = 0; i < layout.per_run; ++i) {
    const std::size_t j = layout.free.size() + i;
    auto& rf = res.runs[i];
    if (u && u->identifiable[j])
      rf.final_depth_factor_se = u->se[j];
    else if (u)
      res.notes.push_back("run " + rf.name +
                          ": its final_depth_factor is not identifiable (J^T J is singular along it)");
    if (at_bound(o.final_depth_factor, rf.final_depth_factor))
      res.notes.push_back("run " + rf.name + ": final_depth_factor = " + fmt(rf.final_depth_factor) +
                          " is at a bound of [" + fmt(o.final_depth_factor.lower) + ", " +
                          fmt(o.final_depth_factor.upper) + "]: widen --factor-range, the optimum may lie beyond");
  }
  if (!res.converged())
    res.notes.push_back("the optimizer did not converge (" + res.optimizer.code + " after " +
                        std::to_string(res.optimizer.evaluations) +
                        " evaluations): the values are its best point so far");

  // Leave-one-run-out: refit without each run, from the full fit's optimum. The refits stop at
  // a step of 1e-7 of the parameters rather than the fit's 1e-10 (Levenberg–Marquardt's step
  // tolerance; NLopt's refits keep the options'): what they report is the spread
  // of C over runs left out (percent), which that tolerance moves by less than 1e-5 of itself,
  // and Levenberg–Marquardt on these non-zero residuals converges only linearly, so the last
  // three decades cost half of each refit's evaluations.
  if (o.leave_one_out && runs.size() >= 2) {
    FitOptions refit = o;
    refit.least_squares.x_rel_tol = std::max(o.least_squares.x_rel_tol, leave_one_out_x_rel_tol);
    std::optional<Profile> profile;
    // A factor the data do not determine makes its run's profile ill-posed (the correction
    // divides by that factor's curvature).
    const bool factors_identified = std::all_of(res.runs.begin(), res.runs.end(), [&](const RunFit& f) {
      return !layout.per_run || f.final_depth_factor_se.has_value();
    });
    if (o.leave_one_out_profile && o.method == FitMethod::lm && layout.free.size() == 1 && factors_identified)
      profile = profile_leave_one_out(pool, runs, layout, o, res.drag, factors);
    if (profile) {
      res.leave_one_out_profile_points = profile_points;
      res.leave_one_out_profile_evaluations = profile->evaluations;
      // One stage for all the refits, over every run's profile (its best: the fit's objective).
      if (o.progress)
        o.progress(
            FitProgress{"leave-one-out profile", profile->evaluations, res.objective, static_cast<int>(runs.size())});
    }
    for (std::size_t r = 0; r < runs.size(); ++r) {
      const std::string stage = "leave-one-out " + std::to_string(r + 1) + "/" + std::to_string(runs.size());
      LeaveOneOut l;
      l.held_out = runs[r].name;
      DragModel d = res.drag;
      if (profile) {
        d.constant = profile->constants[r];
        l.status = OptimizeStatus::converged;
      } else {
        std::vector<std::size_t> rest;
        std::vector<double> rest_factors;
        for (std::size_t i = 0; i < runs.size(); ++i)
          if (i != r) rest.push_back(i), rest_factors.push_back(factors[i]);
        const Layout sub_layout(o, rest.size());
        Models sub = pool.view(runs, rest);
        const auto opt = optimize(sub, sub_layout, refit, sub_layout.point(res.drag, rest_factors), stage);
        d = sub_layout.drag(opt.x);
        l.status = opt.status;
        l.evaluations = opt.evaluations;
      }
      l.constant = d.constant;
      Models held = pool.view(runs, {r});
      if (layout.per_run) {
        // Its plateau is its own: fit only its factor, C and n held at the fit without it.
        const Layout own = Layout::factors_only(d, 1);
        const auto f = optimize(held, own, refit, {factors[r]}, stage);
        l.evaluations += f.evaluations;
        d = own.drag(f.x, 0);
        l.held_out_factor = d.final_depth_factor;
        if (f.status != OptimizeStatus::converged) l.status = f.status;
      }
      l.held_out_rms = std::sqrt(held.mean_square(0, d));
      res.leave_one_out.push_back(l);
    }
  }

  // Cross-check: C against the median of t_half x PGV (the paper's T0 V0), for n = 1.
  std::vector<double> products;
  for (const auto& r : runs)
    if (r.t_half) products.push_back(*r.t_half * r.scene.shaking->pgv());
  if (!products.empty()) res.median_thalf_pgv = median(products);
  res.thalf_pgv_count = products.size();
  res.weak_reasons = weak_reasons(runs, res);
  res.solves = pool.solves();
  return res;
}

std::string FitResult::brief() const {
  std::ostringstream s;
  s << "C = " << fmt(drag.constant) << " m";
  if (const auto* e = estimate(Parameter::constant); e && e->se) s << " +- " << fmt(*e->se, 3);
  s << ", " << sinking::model_names.name(model) << ", rms misfit " << fmt(rms_misfit, 3) << ", "
    << optimize_status_names.name(optimizer.status) << (weak() ? ", weak" : "");
  return s.str();
}

std::string FitResult::summary() const {
  std::ostringstream s;
  s << "fit          " << sinking::model_names.name(model) << " model, " << runs.size() << " H.L. run(s), " << points
    << " points; " << optimizer.algorithm << ": " << optimize_status_names.name(optimizer.status) << " ("
    << optimizer.code << ") after " << optimizer.evaluations << " evaluations"
    << (optimizer.iterations ? " (" + std::to_string(optimizer.iterations) + " iterations)" : "") << ", " << solves
    << " ODE solves in all\n";
  s << "quality      " << quality();
  if (weak()) {
    s << ": the data are too thin to trust C";
    for (const auto& r : weak_reasons) s << "\n  weak: " << r;
  } else {
    s << " (runs long enough, chi drops enough, leave-one-out spread <= 25 %, all parameters identifiable)";
  }
  s << "\n";
  for (const auto& e : parameters) {
    std::string name(parameter_names.name(e.parameter));
    // Dimensionless parameters print without the unit "1".
    const std::string unit = e.parameter == Parameter::constant ? " m" : "";
    s << name << std::string(name.size() < 20 ? 20 - name.size() : 1, ' ') << fmt(e.value) << unit;
    if (e.parameter == Parameter::final_depth_factor && depth_factor_per_run)
      s << "  (median of the runs' own, fitted per run)";
    else if (!e.fitted)
      s << "  (held)";
    else if (!e.identifiable)
      s << "  (not identifiable)";
    else if (e.se)
      s << "  +- " << fmt(*e.se, 3) << unit << " (1 s.e., Gauss-Newton)";
    s << "\n";
  }
  s << "law          t_half = (C / PGV) (PGV / " << fmt(drag.pgv_reference) << " m/s)^(1 - n)\n";
  if (record_runs) {
    const auto* law = motion::find_record_law(record_law);
    s << "record law   " << record_law << " for the " << record_runs
      << " record-driven run(s) (PGV: the record's): " << (law ? law->equation : "") << "\n";
  }
  s << "misfit       rms " << fmt(rms_misfit, 4)
    << " (objective: sum over runs of the mean squared misfit = " << fmt(objective, 4) << "), RSS " << fmt(rss, 4)
    << ", AIC " << fmt(aic, 6) << " (n = " << points << ", k = " << free_parameters << ")\n";
  s << "runs         PGV (m/s)    points  rms misfit" << (depth_factor_per_run ? "  h_inf/h_iso (+- 1 s.e.)" : "")
    << "\n";
  for (const auto& r : runs) {
    s << "  " << fmt(r.pgv, 4) << "  " << r.points << "  " << fmt(r.rms_misfit, 3);
    if (depth_factor_per_run)
      s << "  " << fmt(r.final_depth_factor, 4)
        << (r.final_depth_factor_se ? " +- " + fmt(*r.final_depth_factor_se, 2) : "");
    s << "  " << r.name << "\n";
  }
  if (!leave_one_out.empty()) {
    double lo = leave_one_out.front().constant, hi = lo;
    int evaluations = 0;
    for (const auto& l : leave_one_out)
      lo = std::min(lo, l.constant), hi = std::max(hi, l.constant), evaluations += l.evaluations;
    s << "leave-one-out C from " << fmt(lo) << " to " << fmt(hi) << " m (spread "
      << fmt(100.0 * (hi - lo) / drag.constant, 3) << " % of C)"
      << (depth_factor_per_run ? "; the held-out run's own factor fitted with C, n held" : "") << "; "
      << leave_one_out.size() << " refits, "
      << (leave_one_out_profile_points
              ? "from one profile of C at " + std::to_string(leave_one_out_profile_points) + " values (" +
                    std::to_string(leave_one_out_profile_evaluations) + " evaluations of one run" +
                    (depth_factor_per_run ? ", " + std::to_string(evaluations) + " for the held-out factors)" : ")")
              : std::to_string(evaluations) + " evaluations")
      << "\n";
    for (const auto& l : leave_one_out)
      s << "  without " << l.held_out << ": C = " << fmt(l.constant) << " m, held-out rms misfit "
        << fmt(l.held_out_rms, 3) << (l.held_out_factor ? " (its factor " + fmt(*l.held_out_factor, 4) + ")" : "")
        << (l.status == OptimizeStatus::converged ? "" : " (" + std::string(optimize_status_names.name(l.status)) + ")")
        << "\n";
  }
  if (median_thalf_pgv) {
    s << "cross-check  median(t_half x PGV) over " << thalf_pgv_count << " of " << runs.size()
      << " run(s) with a half-life (h_inf about " << (depth_factor_per_run ? "each run's final depth" : "isostasy")
      << ") = " << fmt(*median_thalf_pgv) << " m vs C = " << fmt(drag.constant) << " m ("
      << fmt(100.0 * (drag.constant - *median_thalf_pgv) / *median_thalf_pgv, 3) << " %)";
    if (drag.pgv_exponent != 1.0) s << "; comparable only for n = 1";
    s << "\n";
  }
  for (const auto& n : notes) s << "note         " << n << "\n";
  return s.str();
}

std::vector<ModelScore> compare_models(const std::vector<ReferenceRun>& runs, const FitOptions& options,
                                       const FitResult* fitted) {
  std::vector<ModelScore> out;
  const bool records = std::any_of(runs.begin(), runs.end(), [](const ReferenceRun& r) { return r.record; });
  std::vector<std::string> laws{options.record_law};
  if (records) {
    laws.clear();
    for (const auto& l : motion::record_laws()) laws.emplace_back(l.name);
  }
  for (const auto& law : laws)
    for (auto m : {sinking::Model::inertial, sinking::Model::overdamped, sinking::Model::linear}) {
      if (records && m == sinking::Model::inertial) continue;  // not fitted under a record law (model_times)
      // The model's Levenberg–Marquardt fit, where NLopt starts: the caller's, or made here.
      std::optional<FitResult> lm_made;
      const FitResult* lm = nullptr;
      for (auto method : {FitMethod::lm, FitMethod::nlopt}) {
        FitOptions o = options;
        o.model = m;
        o.method = method;
        o.record_law = law;
        o.leave_one_out = false;
        if (method == FitMethod::nlopt && lm && !options.compare_nlopt_from_start) {
          // From the optimum, with steps of 1 % of it: BOBYQA builds its model there.
          o.constant.initial = lm->drag.constant;
          o.pgv_exponent.initial = lm->drag.pgv_exponent;
          if (!lm->depth_factor_per_run) o.final_depth_factor.initial = lm->drag.final_depth_factor;
          o.initial_run_factors.clear();
          if (lm->depth_factor_per_run)
            for (const auto& r : lm->runs) o.initial_run_factors.push_back(r.final_depth_factor);
          o.initial_step_fraction = 0.01;
          // A check, not a fit, so its tolerances are these, or the options' where coarser: it
          // stops once a step changes the misfit by under 1e-9 of it, an AIC change of n 1e-9
          // (3e-4 on the ensemble's 270,000 points), far below the differences of ~1 that mean
          // anything, or the parameters by under 1e-6 of themselves (the check starts at the
          // optimum with steps of 1 %: four decades of trust region), where the fit's 1e-12 and
          // 1e-8 made BOBYQA shrink its trust region for hundreds more evaluations without a
          // lower misfit.
          o.optimizer.x_rel_tol = std::max(o.optimizer.x_rel_tol, check_x_rel_tol);
          o.optimizer.f_rel_tol = std::max(o.optimizer.f_rel_tol, check_f_rel_tol);
        }
        if (options.progress)
          o.progress = [&](const FitProgress& p) {
            options.progress({"compare " + (records ? law + " " : std::string()) +
                                  std::string(sinking::model_names.name(m)) + " " +
                                  std::string(fit_method_names.name(method)),
                              p.evaluations, p.best, p.runs});
          };
        ModelScore sc;
        sc.model = m;
        sc.method = method;
        if (records) sc.record_law = law;
        const std::clock_t start = std::clock();
        sc.from_optimum = method == FitMethod::nlopt && lm && !options.compare_nlopt_from_start;
        // The caller's fit is this entry when it is the same model, law and optimizer.
        sc.reused = fitted && method == FitMethod::lm && fitted->method == FitMethod::lm && fitted->model == m &&
                    (!records || fitted->record_law == law);
        try {
          // Held, not copied: a fit carries every run's rows.
          std::optional<FitResult> made;
          const FitResult& r = sc.reused                 ? *fitted
                               : method == FitMethod::lm ? lm_made.emplace(fit_drag(runs, o))
                                                         : made.emplace(fit_drag(runs, o));
          if (method == FitMethod::lm) lm = &r;
          sc.constant = r.drag.constant;
          sc.rms_misfit = r.rms_misfit;
          sc.rss = r.rss;
          sc.points = r.points;
          sc.free_parameters = r.free_parameters;
          sc.aic = r.aic;
          sc.status = r.optimizer.status;
          sc.evaluations = r.optimizer.evaluations;
        } catch (const Error& e) {
          // A model that cannot solve the runs (the linear model without equilibrium, an
          // integration failure) is reported in the table, not fatal for the comparison.
          sc.error = e.what();
        }
        sc.cpu_seconds = static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC;
        out.push_back(sc);
      }
    }
  return out;
}

std::string score_key(const ModelScore& s) {
  std::string law = s.record_law.empty() ? "" : s.record_law + "_";
  std::replace(law.begin(), law.end(), '-', '_');
  return law + std::string(sinking::model_names.name(s.model)) + (s.method == FitMethod::lm ? "" : "_nlopt");
}

std::string comparison_table(const std::vector<ModelScore>& scores) {
  std::ostringstream s;
  const ModelScore* best = nullptr;
  for (const auto& sc : scores)
    if (sc.error.empty() && (!best || sc.aic < best->aic)) best = &sc;
  const bool laws =
      std::any_of(scores.begin(), scores.end(), [](const ModelScore& sc) { return !sc.record_law.empty(); });
  s << "models       " << (laws ? "record law       " : "")
    << "model       optimizer  C (m)       rms misfit  AIC          delta AIC  evaluations  CPU (s)\n";
  for (const auto& sc : scores) {
    auto col = [&](const std::string& v, std::size_t w) {
      s << v << std::string(v.size() < w ? w - v.size() : 1, ' ');
    };
    s << "  ";
    if (laws) col(sc.record_law, 17);
    col(std::string(sinking::model_names.name(sc.model)), 12);
    col(std::string(fit_method_names.name(sc.method)) + (sc.from_optimum ? "*" : ""), 11);
    if (!sc.error.empty()) {
      s << "not fitted: " << sc.error << "\n";
      continue;
    }
    col(fmt(sc.constant), 12);
    col(fmt(sc.rms_misfit, 4), 12);
    col(fmt(sc.aic, 7), 13);
    col(fmt(sc.aic - best->aic, 4), 11);
    col(std::to_string(sc.evaluations), 13);
    s << (sc.reused ? std::string("(the fit)") : fmt(sc.cpu_seconds, 3)) << (&sc == best ? "  <- best" : "")
      << (sc.status == OptimizeStatus::converged ? "" : " (" + std::string(optimize_status_names.name(sc.status)) + ")")
      << "\n";
  }
  if (laws)
    s << "  (under a record law the inertial model is not fitted: the law's mobility is a time warp only for a drag "
         "that sets the time scale alone, the overdamped and linear models)\n";
  for (const auto& sc : scores)
    if (sc.from_optimum) {
      s << "  (nlopt*: the NLopt algorithm started at the lm optimum, a check that it finds no lower misfit there; "
           "--optimizer nlopt fits from the start)\n";
      break;
    }
  return s.str();
}

}  // namespace liquefy::fit
