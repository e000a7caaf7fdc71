// Cost of one sinking trajectory: liquefy's CVODE integrator against the same problem
// written directly on the SUNDIALS 6.4 C API, the closed form, and the whole sink command.
// Problem: models/lab_experiment.toml, inertial model, from rest at h0 to 10 t_half with
// 100 output intervals and no events (no settle tolerance, no bottom).
//
//   build/liquefy_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <cvode/cvode.h>
#include <gsl/gsl_errno.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "liquefy/io/scene_reader.hpp"
#include "liquefy/sinking/closed_form.hpp"
#include "liquefy/sinking/sink.hpp"
#include "liquefy/sinking/sundials_integrator.hpp"

namespace ls = liquefy::sinking;

namespace {

constexpr int n_intervals = 100;

// The lab scene and the schedule every trajectory benchmark integrates.
struct Lab {
  liquefy::io::LoadedScene loaded;
  ls::SinkingParameters p;
  ls::Schedule schedule;
  double t_half = 0.0;
};

const Lab& lab() {
  static const Lab l = [] {
    Lab x;
    x.loaded = liquefy::io::load_scene(LIQUEFY_SOURCE_DIR "/models/lab_experiment.toml");
    x.p = ls::make_parameters(x.loaded.scene);
    x.t_half = x.p.tau * std::numbers::ln2;
    x.schedule.h0 = x.loaded.scene.intruder.initial_depth;
    x.schedule.v0 = 0.0;
    x.schedule.t_end = 10.0 * x.t_half;
    x.schedule.output_interval = x.schedule.t_end / n_intervals;
    // No settle_tolerance, no bottom_depth: the trajectory runs to t_end.
    return x;
  }();
  return l;
}

ls::IntegratorOptions options_for(double rtol) {
  ls::IntegratorOptions o;
  o.rtol = rtol;  // atol default (0: rtol x intruder height)
  return o;
}

double rtol_arg(const benchmark::State& state) { return state.range(0) == 6 ? 1e-6 : 1e-10; }

// liquefy's final depth at this rtol, from a warmed-up integrator (its second trajectory).
double liquefy_final_h(double rtol) {
  const Lab& l = lab();
  ls::SundialsIntegrator integ(options_for(rtol));
  const ls::SinkingProblem prob{ls::Model::inertial, l.p};
  ls::IntegrationResult r;
  integ.integrate(prob, l.schedule, r);
  integ.integrate(prob, l.schedule, r);
  return r.h.back();
}

// ---------------------------------------------------------------------------------------
// 1. liquefy's SundialsIntegrator.

void BM_LiquefyCvode(benchmark::State& state) {
  const Lab& l = lab();
  const double rtol = rtol_arg(state);
  ls::SundialsIntegrator integ(options_for(rtol));
  const ls::SinkingProblem prob{ls::Model::inertial, l.p};
  ls::IntegrationResult result;
  // Warm-up outside the timing: creates the CVODE workspace and sizes the result's vectors.
  integ.integrate(prob, l.schedule, result);
  if (result.status != ls::IntegrationStatus::reached_end) {
    state.SkipWithError(
        ("liquefy: " + std::string(ls::status_names.name(result.status)) + " " + result.message).c_str());
    return;
  }
  for (auto _ : state) {
    integ.integrate(prob, l.schedule, result);
    benchmark::DoNotOptimize(result.h.data());
    benchmark::ClobberMemory();
  }
  state.counters["steps"] = static_cast<double>(result.stats.steps);
  state.counters["rhs"] = static_cast<double>(result.stats.rhs_evals);
  state.counters["h_final"] = result.h.back();
}
BENCHMARK(BM_LiquefyCvode)->Arg(6)->Arg(10)->ArgName("rtol_1e-")->Unit(benchmark::kMicrosecond);

// ---------------------------------------------------------------------------------------
// 2. The same problem on the bare SUNDIALS 6.4 C API.

struct BareData {
  double r = 0.0;       // m, sphere radius
  double height = 0.0;  // m, 2 r
  double volume = 0.0;  // m^3
  double mass = 0.0;    // kg, rho_B V
  double rho_eff = 0.0;
  double alpha = 0.0;
  double g = 0.0;
};

inline double sphere_vim(const BareData& d, double h) {
  if (h <= 0.0) return 0.0;
  if (h >= d.height) return d.volume;
  return std::numbers::pi / 3.0 * (3.0 * d.r * h * h - h * h * h);
}

inline double sphere_area(const BareData& d, double h) {
  if (h <= 0.0 || h >= d.height) return 0.0;
  return std::numbers::pi * (2.0 * d.r * h - h * h);
}

int bare_rhs(sunrealtype, N_Vector y, N_Vector ydot, void* ud) {
  const auto& d = *static_cast<const BareData*>(ud);
  const double* yy = N_VGetArrayPointer(y);
  double* dy = N_VGetArrayPointer(ydot);
  dy[0] = yy[1];
  dy[1] = (d.g * (d.mass - d.rho_eff * sphere_vim(d, yy[0])) - d.alpha * yy[1]) / d.mass;
  return 0;
}

int bare_jac(sunrealtype, N_Vector y, N_Vector, SUNMatrix J, void* ud, N_Vector, N_Vector, N_Vector) {
  const auto& d = *static_cast<const BareData*>(ud);
  const double h = N_VGetArrayPointer(y)[0];
  SM_ELEMENT_D(J, 0, 0) = 0.0;
  SM_ELEMENT_D(J, 0, 1) = 1.0;
  SM_ELEMENT_D(J, 1, 0) = -d.g * d.rho_eff * sphere_area(d, h) / d.mass;
  SM_ELEMENT_D(J, 1, 1) = -d.alpha / d.mass;
  return 0;
}

// The one event liquefy registers for this schedule: full immersion (no settling, no
// layer bottom), so both loops do the same root-finding work.
int bare_roots(sunrealtype, N_Vector y, sunrealtype* gout, void* ud) {
  const auto& d = *static_cast<const BareData*>(ud);
  gout[0] = d.height - N_VGetArrayPointer(y)[0];
  return 0;
}

#define BARE_CHECK(call)                                      \
  do {                                                        \
    if ((call) < 0) {                                         \
      std::fprintf(stderr, "bare CVODE: %s failed\n", #call); \
      ok = false;                                             \
    }                                                         \
  } while (0)

// One CVODE set up once; run() integrates one trajectory with CVodeReInit.
class BareCvode {
 public:
  BareCvode(const ls::SinkingParameters& p, double rtol, bool with_roots) {
    d_.r = p.shape.radius;
    d_.height = 2.0 * p.shape.radius;
    d_.volume = p.volume;
    d_.mass = p.mass;
    d_.rho_eff = p.rho_eff;
    d_.alpha = p.alpha;
    d_.g = p.g;
    tau_ = p.tau;
    rtol_ = rtol;
    h_.resize(n_intervals + 1);

    BARE_CHECK(SUNContext_Create(nullptr, &ctx_));
    y_ = N_VNew_Serial(2, ctx_);
    abstol_ = N_VNew_Serial(2, ctx_);
    const double atol_h = rtol * d_.height;  // liquefy's absolute_tolerance with atol = 0
    N_VGetArrayPointer(abstol_)[0] = atol_h;
    N_VGetArrayPointer(abstol_)[1] = atol_h / tau_;
    N_VConst(0.0, y_);
    mem_ = CVodeCreate(CV_BDF, ctx_);
    BARE_CHECK(CVodeInit(mem_, bare_rhs, 0.0, y_));
    BARE_CHECK(CVodeSVtolerances(mem_, rtol_, abstol_));
    BARE_CHECK(CVodeSetUserData(mem_, &d_));
    A_ = SUNDenseMatrix(2, 2, ctx_);
    LS_ = SUNLinSol_Dense(y_, A_, ctx_);
    BARE_CHECK(CVodeSetLinearSolver(mem_, LS_, A_));
    BARE_CHECK(CVodeSetJacFn(mem_, bare_jac));
    BARE_CHECK(CVodeSetMaxNumSteps(mem_, 100000));
    if (with_roots) {
      BARE_CHECK(CVodeRootInit(mem_, 1, bare_roots));
      int dirs[1] = {-1};
      BARE_CHECK(CVodeSetRootDirection(mem_, dirs));
    }
    if (!y_ || !abstol_ || !mem_ || !A_ || !LS_) ok = false;
  }
  ~BareCvode() {
    CVodeFree(&mem_);
    SUNLinSolFree(LS_);
    SUNMatDestroy(A_);
    N_VDestroy(abstol_);
    N_VDestroy(y_);
    SUNContext_Free(&ctx_);
  }
  BareCvode(const BareCvode&) = delete;
  BareCvode& operator=(const BareCvode&) = delete;

  // One trajectory; false on a CVODE failure.
  bool run(const ls::Schedule& s) {
    double* y = N_VGetArrayPointer(y_);
    y[0] = s.h0;
    y[1] = s.v0;
    if (CVodeReInit(mem_, 0.0, y_) < 0) return false;
    if (CVodeSetStopTime(mem_, s.t_end) < 0) return false;
    h_[0] = y[0];
    const double dt = s.t_end / n_intervals;
    for (int k = 1; k <= n_intervals;) {
      const double tout = k == n_intervals ? s.t_end : k * dt;
      double t = 0.0;
      const int flag = CVode(mem_, tout, y_, &t, CV_NORMAL);
      if (flag < 0) return false;
      if (flag == CV_ROOT_RETURN && t < tout * (1.0 - 1e-12)) continue;
      h_[static_cast<std::size_t>(k)] = y[0];
      ++k;
    }
    return true;
  }
  [[nodiscard]] double h_final() const { return h_.back(); }
  [[nodiscard]] long steps() const {
    long n = 0;
    CVodeGetNumSteps(mem_, &n);
    return n;
  }
  [[nodiscard]] long rhs_evals() const {
    long n = 0;
    CVodeGetNumRhsEvals(mem_, &n);
    return n;
  }
  bool ok = true;

 private:
  BareData d_;
  double tau_ = 0.0, rtol_ = 0.0;
  SUNContext ctx_ = nullptr;
  N_Vector y_ = nullptr, abstol_ = nullptr;
  SUNMatrix A_ = nullptr;
  SUNLinearSolver LS_ = nullptr;
  void* mem_ = nullptr;
  std::vector<double> h_;
};

void bare_benchmark(benchmark::State& state, bool with_roots) {
  const Lab& l = lab();
  const double rtol = rtol_arg(state);
  BareCvode bare(l.p, rtol, with_roots);
  if (!bare.ok || !bare.run(l.schedule)) {
    state.SkipWithError("bare CVODE set-up or first trajectory failed");
    return;
  }
  // Once, before the loop: the bare loop solves the same problem as liquefy.
  const double ref = liquefy_final_h(rtol);
  const double rel = std::abs(bare.h_final() - ref) / std::abs(ref);
  if (!(rel <= 10.0 * rtol)) {
    state.SkipWithError(("bare h_final " + std::to_string(bare.h_final()) + " vs liquefy " + std::to_string(ref) +
                         ": relative difference " + std::to_string(rel) + " > 10 rtol")
                            .c_str());
    return;
  }
  for (auto _ : state) {
    if (!bare.run(l.schedule)) {
      state.SkipWithError("bare CVODE failed");
      break;
    }
    benchmark::ClobberMemory();
  }
  state.counters["steps"] = static_cast<double>(bare.steps());
  state.counters["rhs"] = static_cast<double>(bare.rhs_evals());
  state.counters["h_final"] = bare.h_final();
  state.counters["rel_vs_liquefy"] = rel;
}

void BM_BareCvode(benchmark::State& state) { bare_benchmark(state, true); }
void BM_BareCvodeNoRoots(benchmark::State& state) { bare_benchmark(state, false); }
BENCHMARK(BM_BareCvode)->Arg(6)->Arg(10)->ArgName("rtol_1e-")->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BareCvodeNoRoots)->Arg(6)->Arg(10)->ArgName("rtol_1e-")->Unit(benchmark::kMicrosecond);

// ---------------------------------------------------------------------------------------
// 3. The closed-form linear solution, one point per iteration.

void BM_ClosedFormPoint(benchmark::State& state) {
  const Lab& l = lab();
  const double h0 = l.schedule.h0, h_eq = *l.p.h_eq, tau = l.p.tau;
  const double t_end = l.schedule.t_end;
  const double dt = t_end / 1021.0;  // t walks over [0, t_end), never the same twice in a row
  double t = 0.0;
  for (auto _ : state) {
    const double h = h_eq + (h0 - h_eq) * ls::linear_ratio(t, tau);
    benchmark::DoNotOptimize(h);
    t += dt;
    if (t >= t_end) t -= t_end;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ClosedFormPoint);

// ---------------------------------------------------------------------------------------
// 5. Every registered integrator on the lab scene at one setting: rtol 1e-6 for the
// adaptive methods, a step of 1/8 (rk4) or 1/512 (euler) of the output interval for the
// fixed-step ones. Each solves the first of inertial, overdamped, linear it supports (the
// exact solutions do not solve the inertial model); `max_err_m` is the largest |h - h_ref|
// on the output grid against cvode-bdf at rtol 1e-12 on the same model, so cost and
// accuracy are read side by side (the full curves: `liquefy chart work-precision`).

double max_error_m(const ls::IntegrationResult& r, const ls::IntegrationResult& ref) {
  double e = 0.0;
  for (std::size_t i = 0; i < std::min(r.h.size(), ref.h.size()); ++i) e = std::max(e, std::abs(r.h[i] - ref.h[i]));
  return e;
}

void BM_Integrator(benchmark::State& state, const ls::IntegratorEntry* entry) {
  const Lab& l = lab();
  ls::IntegratorOptions o = options_for(1e-6);
  if (entry->name == "rk4") o.fixed_step = l.schedule.output_interval / 8.0;
  if (entry->name == "euler") o.fixed_step = l.schedule.output_interval / 512.0;
  auto integ = entry->make(o);
  std::optional<ls::SinkingProblem> prob;
  for (const ls::Model m : {ls::Model::inertial, ls::Model::overdamped, ls::Model::linear})
    if (integ->supports({m, l.p}, l.schedule, nullptr)) {
      prob = ls::SinkingProblem{m, l.p};
      break;
    }
  if (!prob) {
    state.SkipWithError("solves none of the lab scene's models");
    return;
  }
  ls::IntegrationResult result;
  integ->integrate(*prob, l.schedule, result);  // warm-up: workspaces and vectors
  if (!ls::is_success(result.status)) {
    state.SkipWithError((std::string(ls::status_names.name(result.status)) + " " + result.message).c_str());
    return;
  }
  for (auto _ : state) {
    integ->integrate(*prob, l.schedule, result);
    benchmark::DoNotOptimize(result.h.data());
    benchmark::ClobberMemory();
  }
  const auto ref = ls::SundialsIntegrator(options_for(1e-12)).integrate(*prob, l.schedule);
  state.counters["steps"] = static_cast<double>(result.stats.steps);
  state.counters["rhs"] = static_cast<double>(result.stats.rhs_evals);
  state.counters["max_err_m"] = max_error_m(result, ref);
  state.counters["h_final"] = result.h.back();
  state.SetLabel(std::string(ls::model_names.name(prob->model)));
}

// ---------------------------------------------------------------------------------------
// 4. The sink command minus I/O: regime, model choice, integration, report.

void BM_SinkEndToEnd(benchmark::State& state) {
  const Lab& l = lab();
  ls::SinkReport r;
  for (auto _ : state) {
    r = ls::run_sink(l.loaded.scene, l.loaded.solver);
    // A pointer, not the double: DoNotOptimize's "+m,r" on a double lvalue miscompiles with
    // GCC (google/benchmark#903) and zeroed h_final here.
    benchmark::DoNotOptimize(r.result.h.data());
    benchmark::ClobberMemory();
  }
  state.counters["steps"] = static_cast<double>(r.result.stats.steps);
  state.counters["points"] = static_cast<double>(r.result.t.size());
  state.counters["h_final"] = r.h_final;
  state.SetLabel(std::string(r.choice.model ? ls::model_names.name(*r.choice.model) : "none") + ", " +
                 r.choice.integrator);
}
BENCHMARK(BM_SinkEndToEnd)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  gsl_set_error_handler_off();
  benchmark::Initialize(&argc, argv);
  for (const auto& e : ls::integrator_registry())
    benchmark::RegisterBenchmark(("BM_Integrator/" + std::string(e.name)).c_str(), BM_Integrator, &e)
        ->Unit(benchmark::kMicrosecond);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
