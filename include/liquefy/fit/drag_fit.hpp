// Calibration of the PGV drag law against reference runs (DESIGN.md section 1, "Sinking
// dynamics"; section 3, "Calibration"): the drag constant C (m), optionally the PGV exponent n
// and a final-depth factor h_inf / h_iso, fitted by least squares of the model's chi(t) against
// each H.L. run's chi(t), with Gauss-Newton standard errors, a leave-one-run-out check and a
// comparison of the three sinking models. The model runs through the same sinking integrators
// as `liquefy sink`. Pure computation: reading files is io's job.
#pragma once

#include "liquefy/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "liquefy/analysis/trajectory.hpp"
#include "liquefy/fit/optimizer.hpp"
#include "liquefy/motion/ground_motion.hpp"
#include "liquefy/motion/record_law.hpp"
#include "liquefy/physics/scene.hpp"
#include "liquefy/sinking/integrator.hpp"
#include "liquefy/sinking/model.hpp"

namespace liquefy::fit {

// One reference run: a measured trajectory and the scene it was measured in.
struct ReferenceRun {
  std::string name;                 // its file, for messages and the report
  analysis::Trajectory trajectory;  // t_s, chi (1) are fitted
  // The run's porosity, shaking and h0; its [drag] is replaced. Under a record its shaking
  // is the record's equivalent sine (physics::implied_sine: the drag's PGV and alpha_0).
  physics::Scene scene;
  std::optional<double> t_half;  // s, a measured half-life (optional): the C cross-check
  // A run driven by a record: the motion the walls followed, windowed and scaled as they
  // had it, its first sample at the trajectory's t = 0 (io's loader rebuilds it from the
  // header's `# motion:` lines). The fit drives the model with FitOptions::record_law's
  // mobility of it (motion/record_law.hpp); none: a sine-driven run.
  std::optional<motion::GroundMotion> record;
};

// A run's scene: `base` (intruder shape and density, grain and fluid densities, friction) with
// the run header's (trajectory.header, analysis/run_header.hpp) bed porosity, shaking
// (amplitude PGV / (2 pi f), frequency f, or f from Gamma, no duration) and initial depth h0.
// Throws ConfigError naming the trajectory's file, the key and its range.
physics::Scene run_scene(const physics::Scene& base, const analysis::Trajectory& trajectory);
// A reference run from a trajectory: run_scene, plus an optional measured half-life (s) and,
// for a record-driven run, the record that drove it.
ReferenceRun make_reference_run(const physics::Scene& base, analysis::Trajectory trajectory,
                                std::optional<double> t_half = std::nullopt,
                                std::optional<motion::GroundMotion> record = std::nullopt);

// The values of the drag model. C and n define t_half = (C / PGV) (PGV / pgv_reference)^(1 - n);
// final_depth_factor moves the model's equilibrium to factor x h_iso by the effective density
// the ODE sees, rho_eff' = rho_B V / V_im(factor h_iso) (chi is still measured against the true
// isostatic volume, like the data's).
struct DragModel {
  double constant = 0.02;           // m, C
  double pgv_exponent = 1.0;        // 1, n
  double pgv_reference = 0.01;      // m/s
  double final_depth_factor = 1.0;  // 1, h_inf / h_iso
};

// A record-driven run's model times (physics::mobile_times of `law`'s mobility, with the
// run's Gamma_HL and drag exponent n = drag.pgv_exponent), or the run's own times for a
// sine-driven run. Under a record only the overdamped and linear models are fitted: their
// drag only sets the time scale, so the law's mobility m(t) is exactly the time warp
// tau(t) = integral of m dt, and one solve of the equivalent sine answers every C. The
// inertial model's velocity would need a solve per stretch of constant mobility; model
// `inertial` with a record-driven run is a ConfigError naming the run.
std::vector<double> model_times(const ReferenceRun& run, sinking::Model model, std::string_view law,
                                const DragModel& drag);

// The model's chi at each of the run's times (chi(h0) for t <= 0: at rest before shaking),
// integrated on the run's span with `model` through the sinking integrator registry (closed
// form where it is exact, else cvode-bdf); a record-driven run through `law` (model_times).
// Throws NumericalError when the integrator fails, ConfigError when the model cannot solve
// the run (the linear model without equilibrium, the inertial model under a record).
std::vector<double> model_chi(const ReferenceRun& run, const DragModel& drag, sinking::Model model,
                              const sinking::IntegratorOptions& integrator = {},
                              std::string_view law = motion::default_record_law);

// The model as the fit evaluates it: chi at the run's times and its exact derivatives
// d chi / dC (1/m), d chi / dn, d chi / d factor. For the overdamped and linear models one solve
// at `reference` (same factor) answers `drag` by rescaling time (C and n set only the time
// scale), for the inertial model a solve at `drag` carries CVODES forward sensitivities.
// `solves` counts the ODE solves it took (1 for the rescaled models: the reference).
struct ModelResponse {
  std::vector<double> chi, d_constant, d_exponent, d_factor;
  long solves = 0;
};
ModelResponse model_response(const ReferenceRun& run, const DragModel& drag, sinking::Model model,
                             const DragModel& reference,
                             const sinking::IntegratorOptions& integrator = {1e-9, 0.0, 100000},
                             std::string_view law = motion::default_record_law);

enum class Parameter { constant, pgv_exponent, final_depth_factor };
inline constexpr auto parameter_names =
    make_names(std::pair{Parameter::constant, "constant"}, std::pair{Parameter::pgv_exponent, "pgv_exponent"},
               std::pair{Parameter::final_depth_factor, "final_depth_factor"});
// "m" or "1".
const char* parameter_unit(Parameter p);

// Initial value and bounds of one parameter (its unit: parameter_unit).
struct ParameterRange {
  double initial = 0.0;
  double lower = 0.0;
  double upper = 0.0;
};

// How the fit minimizes: Levenberg–Marquardt on the exact Jacobian (GSL, the default), or any
// NLopt algorithm on the objective alone (FitOptions::optimizer).
enum class FitMethod { lm, nlopt };
inline constexpr auto fit_method_names =
    make_names(std::pair{FitMethod::lm, "lm"}, std::pair{FitMethod::nlopt, "nlopt"});

// Where a fit is, for a progress line: the stage ("fit", "leave-one-out 3/13"), the objective
// evaluations of that stage, its best objective so far and the runs it sums over.
struct FitProgress {
  std::string stage;
  int evaluations = 0;
  double best = 0.0;  // sum over runs of the mean squared misfit
  int runs = 1;
  // 1, the typical run's rms misfit at the best point: sqrt(best / runs).
  [[nodiscard]] double rms() const { return std::sqrt(best / std::max(runs, 1)); }
};

inline OptimizerOptions default_fit_optimizer() {
  OptimizerOptions o;
  o.max_evaluations = 5000;
  return o;
}

struct FitOptions {
  sinking::Model model = sinking::Model::inertial;  // the sinking model fitted
  bool fit_exponent = false;                        // also n (needs runs at two PGVs or more)
  bool fit_depth_factor = false;                    // also h_inf / h_iso, one shared by all runs
  // Instead: one h_inf / h_iso per run (bounds and start: final_depth_factor), fitted jointly
  // with C (and n), so that C measures only the time scale while each run levels off at its
  // own depth (the paper's half-life procedure picks h_inf per run). Exclusive with
  // fit_depth_factor.
  bool depth_factor_per_run = false;
  // m: C. From 0.1 mm to 10 m: t_half from milliseconds to hours at centimetre-per-second PGVs.
  ParameterRange constant{0.02, 1e-4, 10.0};
  ParameterRange pgv_exponent{1.0, 0.1, 5.0};        // 1: the scene reader's range (0, 5]
  ParameterRange final_depth_factor{1.0, 0.5, 1.5};  // 1: the paper's G.E.L. range 0.7-1, widened
  double pgv_reference = 0.01;                       // m/s, where t_half = C / PGV whatever n
  // 5000 evaluations, not the minimizer's 2000: with a factor per run k = R + 1 (+ n), BOBYQA
  // needs 2k + 1 just for its first quadratic model, and on the DEM runs (plateau mismatch,
  // correlated factors) it took ~100-135 k to converge (926 for k = 9, 1339 for k = 10), so
  // 15 runs with n (k = 17) need ~2300. A fit that converges earlier stops earlier; only the
  // global algorithms' stage (3/4 of the budget) spends it all.
  OptimizerOptions optimizer = default_fit_optimizer();  // method nlopt
  FitMethod method = FitMethod::lm;
  LeastSquaresOptions least_squares;  // method lm
  // Called as the fit goes (each iteration of lm, every 50th evaluation of nlopt); empty: none.
  std::function<void(const FitProgress&)> progress;
  // The integrator's tolerances: the misfit must be smooth to well below the fitted change,
  // rtol 1e-9 keeps the integration noise ~1e-9 in chi, far below any data's noise.
  sinking::IntegratorOptions integrator{1e-9, 0.0, 100000};
  bool leave_one_out = true;  // refit without each run (costs one fit per run)
  // Where C is the only shared parameter (n held, a factor per run or none) and the method is
  // lm, the leave-one-out takes every refit from one profile of C (fit_drag): false, a full
  // refit per run instead (what the profile is checked against).
  bool leave_one_out_profile = true;
  // With depth_factor_per_run: each run's start factor (empty: final_depth_factor.initial for all).
  std::vector<double> initial_run_factors;
  // NLopt's initial step, as a fraction of each start value (0.1: C spans decades); smaller
  // when starting at an optimum found otherwise.
  double initial_step_fraction = 0.1;
  // The comparison's NLopt fits start where the model's Levenberg–Marquardt fit ended (a check
  // that NLopt finds no lower misfit there, at a fraction of the cost), or, true, from the same
  // start as it (an independent search; on the DEM runs ~20 s CPU more).
  bool compare_nlopt_from_start = false;
  // How a record-driven run's record drives the drag (motion/record_law.hpp's registry);
  // sine-driven runs ignore it. compare_models fits every law when a run is record-driven.
  std::string record_law = std::string(motion::default_record_law);
  // Threads evaluating the runs' models side by side (each run's model is its own: the result
  // does not depend on the count); 0: all cores.
  int threads = 0;

  // Problems with the options, one string each, "name = value violates constraint".
  [[nodiscard]] Problems problems() const;
};

struct ParameterEstimate {
  Parameter parameter = Parameter::constant;
  double value = 0.0;        // parameter_unit
  bool fitted = false;       // false: held at its initial value
  std::optional<double> se;  // standard error; none when not fitted or not identifiable
  bool identifiable = true;  // false: the data cannot tell it apart (J^T J singular along it)
};

struct RunFit {
  std::string name;
  double pgv = 0.0;         // m/s
  long points = 0;          // fitted points
  double rms_misfit = 0.0;  // 1, sqrt(mean (chi_model - chi)^2) over the run
  // 1, h_inf / h_iso the run was modelled with: its own fitted one with depth_factor_per_run,
  // else the shared one.
  double final_depth_factor = 1.0;
  std::optional<double> final_depth_factor_se;  // 1; only with depth_factor_per_run, when identifiable
  std::vector<double> t, chi, chi_model;        // s, 1, 1
};

struct LeaveOneOut {
  std::string held_out;       // the run left out
  double constant = 0.0;      // m, C fitted without it
  double held_out_rms = 0.0;  // 1, rms misfit of that fit on the held-out run
  // 1, with depth_factor_per_run: the held-out run's own factor, fitted alone with C and n held
  // at the fit without it (the run's plateau is not predictable from the others', its time
  // scale is what is tested).
  std::optional<double> held_out_factor;
  OptimizeStatus status = OptimizeStatus::failed;
  // Of the refit and the held-out run's factor fit; from a profile of C (FitResult::
  // leave_one_out_profile_points), of the factor fit only (the profile's are counted there).
  int evaluations = 0;
};

struct FitResult {
  sinking::Model model = sinking::Model::inertial;
  FitMethod method = FitMethod::lm;
  std::string record_law;    // the law record-driven runs were fitted under; "" when none was
  int record_runs = 0;       // how many of the runs were record-driven
  OptimizeResult optimizer;  // status, evaluations, the backend's code, algorithm
  // The fitted values (held parameters at their initial value); with depth_factor_per_run its
  // final_depth_factor is the median of the runs' factors (RunFit::final_depth_factor).
  DragModel drag;
  bool depth_factor_per_run = false;
  std::vector<ParameterEstimate> parameters;  // C, n, the shared factor (fitted or held)
  // The objective: sum over runs of the mean squared misfit, (1/N_r) sum_i (chi_model - chi)^2,
  // so that a long run does not outweigh a short one.
  double objective = 0.0;
  double rss = 0.0;         // 1, unweighted sum of squares over all points
  long points = 0;          // n, all fitted points
  int free_parameters = 0;  // k (with a factor per run: R of them among these)
  double aic = 0.0;         // n ln(RSS / n) + 2 k
  double rms_misfit = 0.0;  // 1, sqrt(objective / runs): the typical run's rms misfit
  std::vector<RunFit> runs;
  std::vector<LeaveOneOut> leave_one_out;  // empty unless asked and at least two runs
  // The profile of C the leave-one-out took its refits from: its C values (0: refits, one
  // per run) and the evaluations of one run's model it took (the factor fits and derivatives).
  int leave_one_out_profile_points = 0;
  int leave_one_out_profile_evaluations = 0;
  // m, median over runs with a measured half-life of t_half x PGV: C for n = 1.
  std::optional<double> median_thalf_pgv;
  std::size_t thalf_pgv_count = 0;  // runs with a measured half-life, over which that median is
  std::vector<std::string> notes;
  // Why the data are too thin to trust C (runs too short, chi drop small, leave-one-out spread
  // above 25 %, a parameter not identifiable); empty: the fit is not weak.
  std::vector<std::string> weak_reasons;
  long solves = 0;  // ODE solves, all stages (the cost)

  [[nodiscard]] bool weak() const { return !weak_reasons.empty(); }
  // "weak" or "sound": the fit's status for reports, JSON and the calibration file.
  [[nodiscard]] const char* quality() const { return weak() ? "weak" : "sound"; }
  [[nodiscard]] bool converged() const { return optimizer.status == OptimizeStatus::converged; }
  [[nodiscard]] const ParameterEstimate* estimate(Parameter p) const;
  [[nodiscard]] std::string brief() const;    // one line
  [[nodiscard]] std::string summary() const;  // the full report
};

// Fits the drag model to `runs` (at least one). Throws ConfigError for bad options or a run the
// model cannot solve; an error inside the objective (a NumericalError of the integrator)
// surfaces as itself. Not converging is the status optimizer.status.
FitResult fit_drag(const std::vector<ReferenceRun>& runs, const FitOptions& options);

// Which reduction the data supports: the same fit for each sinking model (no leave-one-out),
// by each optimizer (Levenberg–Marquardt and the NLopt algorithm of the options), so that a
// disagreement between them shows; with a record-driven run, for each record law too (the
// laws share the data, so their AICs compare directly).
struct ModelScore {
  sinking::Model model = sinking::Model::inertial;
  FitMethod method = FitMethod::lm;
  std::string record_law;     // "" unless a run is record-driven
  int evaluations = 0;        // objective (residual) evaluations
  double cpu_seconds = 0.0;   // s, process CPU time of the fit
  bool from_optimum = false;  // NLopt started at the model's Levenberg–Marquardt optimum
  bool reused = false;        // the caller's fit of these runs and options, not fitted again
  double constant = 0.0;      // m, fitted C
  double rms_misfit = 0.0;    // 1
  double rss = 0.0;           // 1
  long points = 0;
  int free_parameters = 0;
  double aic = 0.0;  // lower is better; differences above ~10 are decisive
  OptimizeStatus status = OptimizeStatus::failed;
  std::string error;  // why the model could not be fitted ("" when it was)
};
// `fitted`, where given, is fit_drag(runs, options) already made: its model's
// Levenberg–Marquardt entry is taken from it instead of fitted again.
std::vector<ModelScore> compare_models(const std::vector<ReferenceRun>& runs, const FitOptions& options,
                                       const FitResult* fitted = nullptr);
// A score's name in `fit --json` and Python's fit (aic_<name>, ...): [law_]model[_nlopt], the
// law's '-' as '_' (threshold_gated_overdamped), the Levenberg–Marquardt fit without suffix.
std::string score_key(const ModelScore& score);
// A table of the scores, best AIC marked.
std::string comparison_table(const std::vector<ModelScore>& scores);

}  // namespace liquefy::fit
