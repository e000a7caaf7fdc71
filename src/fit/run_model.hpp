// One reference run's model chi(t) and its exact derivatives with respect to the fitted
// parameters (internal to fit). This is where the fit's time goes, so it exploits the models'
// structure:
// - overdamped and linear: C and n enter only through the time scale t_half, since
//   alpha h' = F(h) with alpha proportional to t_half gives h(t; t_half) = h(t t_ref / t_half;
//   t_ref). One solve at t_ref (per depth factor), kept, answers every C and n by a cubic Hermite
//   interpolation per sample, and d chi / dC, d chi / dn follow from h' exactly;
// - inertial: a solve per parameter point, with CVODES forward sensitivities for the
//   derivatives (sensitivity.hpp).
// The depth factor changes the ODE itself: its derivative is a forward sensitivity in both.
#pragma once

#include <array>
#include <span>
#include <vector>

#include "liquefy/fit/drag_fit.hpp"
#include "liquefy/sinking/integrator.hpp"
#include "sensitivity.hpp"

namespace liquefy::fit::detail {

// Sinking parameters of a run under a drag model: make_parameters of its scene with the drag,
// then the equilibrium moved to factor x h_iso through the effective density (t_half kept).
sinking::SinkingParameters parameters_for(const ReferenceRun& run, const DragModel& d);

// s, the run's t_half under d: (C / PGV) (PGV / pgv_reference)^(1 - n).
double time_scale(const DragModel& d, double pgv);

// Which derivatives to compute (bits).
enum Derivative : unsigned { d_constant = 1u, d_exponent = 2u, d_factor = 4u };

struct Response {
  std::vector<double> chi;               // 1, at the run's times
  std::array<std::vector<double>, 3> d;  // d chi / dC (1/m), d chi / dn, d chi / d factor: those asked
};

class RunModel {
 public:
  // `integrator`: its rtol and max_steps apply (FitOptions::integrator). `times`: the model
  // time of each of the run's times (fit::model_times: the record law's time warp for a
  // record-driven run, the run's own times otherwise); rescaled models only when it differs.
  RunModel(const ReferenceRun& run, sinking::Model model, const sinking::IntegratorOptions& integrator,
           std::vector<double> times);

  // chi at the run's times under `d`, with the derivatives in `derivatives`. The reference is
  // valid until the next call.
  const Response& at(const DragModel& d, unsigned derivatives);

  [[nodiscard]] long solves() const { return solves_; }  // ODE solves so far

  // Reference points per rescaled solve, over 1 to 6 times the run (1.5 when made): about the
  // density of a 6 s DEM run's 1200 rows. Cubic Hermite from h and h' errs by ~(dt / t_half)^4
  // / 384 of the sinking, ~1e-11 at dt = 6 ms, t_half = 0.7 s; each output point costs CVODE's
  // dense output, about half of a solve's time at the old 1000 points per run.
  static constexpr int reference_points = 1500;
  // The inertial grid's size (grid_).
  static constexpr int inertial_grid_points = 1500;

 private:
  bool rescaled() const { return model_ != sinking::Model::inertial; }
  void solve_reference(const DragModel& d, bool with_factor, double t_end_needed);
  void solve(const sinking::SinkingProblem& problem, std::span<const double> times, std::span<const ParameterMotion> m,
             Sensitivities& out, const DragModel& d);
  std::vector<ParameterMotion> motions(const DragModel& d, unsigned derivatives) const;

  const ReferenceRun* run_;
  sinking::Model model_;
  sinking::IntegratorOptions integrator_;
  double pgv_;  // m/s
  double v_inf_ = 0.0, v0_ = 0.0, h0_ = 0.0;
  long solves_ = 0;
  std::vector<double> times_;       // model times at the run's times (rescaled models)
  std::vector<double> positive_t_;  // the run's times after 0 (the direct solve's outputs)
  // Inertial, a long run (over 2 x inertial_grid_points times): the direct solve's outputs
  // instead, inertial_grid_points times graded as t_end (j / N)^2, and the run's times by cubic Hermite from
  // (h, h') and (s, s') there. CVODES's dense output per time was most of a solve at a DEM run's
  // 10,001 rows; the graded grid is ~5 us apart at the start, where the inertial transient
  // (m / alpha, milliseconds) is, and 2 t_end / N at the end, where the motion has slowed.
  std::vector<double> grid_;
  Response out_;

  // Rescaled models: the reference solve.
  bool have_reference_ = false;
  double ref_factor_ = 0.0, ref_t_half_ = 0.0, ref_span_ = 0.0;
  bool ref_has_factor_ = false;
  std::vector<double> ref_t_;
  Sensitivities ref_;

  // Inertial: the last point, to answer a repeated call without a solve.
  bool have_last_ = false;
  DragModel last_{};
  unsigned last_derivatives_ = 0;
  Sensitivities direct_;
};

}  // namespace liquefy::fit::detail
