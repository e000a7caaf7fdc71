// A-priori error bounds of the cheaper sinking models against the inertial one, for
// --model auto's accuracy ladder (sink.hpp, SinkOptions::tolerance). Every bound is on
//   E = max_t |h_model(t) - h_inertial(t)| / D,
// both curves from the same h0 at rest, D = |h0 - h_eq| (m), or the intruder height
// without an equilibrium. Pure functions of the parameters and h0; SI units (m, s, kg).
#pragma once

#include <limits>
#include <string>

#include "liquefy/sinking/model.hpp"

namespace liquefy::sinking {

// A bound and, where it is infinite (the argument behind it does not hold), why.
struct ErrorBound {
  double value = std::numeric_limits<double>::infinity();  // 1, of D
  std::string why;                                         // what it is made of, or why it does not apply
};

// m, the scale D errors are measured against: |h0 - h_eq|, or the intruder height H
// without an equilibrium (it sinks through: at most H before it is fully immersed).
double motion_scale(const SinkingParameters& p, double h0);

// m^2, the largest waterline area S(h) over the depths between a and b.
double max_waterline_between(const physics::Shape& s, double a, double b);

// (a) The exact overdamped curve against the inertial one: 2 (m/alpha) |h'_od(h0)| / D.
ErrorBound inertial_lag_bound(const SinkingParameters& p, double h0);
// Its value alone, allocation-free (inf where the motion may overshoot): for sink --batch.
double inertial_lag(const SinkingParameters& p, double h0);

// (b) The linear exponential against the nonlinear overdamped curve:
// |V_im(h0) - V_im(h_eq) - beta (h0 - h_eq)| / (beta D) <= max |V_im''| D / (2 beta).
ErrorBound linearization_bound(const SinkingParameters& p, double h0);
// Its value alone, allocation-free (inf where it does not apply): for sink --batch.
double linearization_error(const SinkingParameters& p, double h0);

// (c) The ODE rungs' integration error. CVODE controls the local error against
// rtol |h| + atol; on these contracting relaxations its global error stays within a few
// rtol h_scale (the property test measures it against a 1e-11 reference), counted as
// ode_error_per_rtol rtol h_scale / D, h_scale = max(H, |h0|, |h_eq|) the largest depth on
// the path. The ODE rungs run at the rtol that makes that ode_error_share of the
// tolerance (or the options' rtol, if tighter; never below min_ode_rtol) and atol = rtol D.
inline constexpr double ode_error_per_rtol = 100.0;
inline constexpr double ode_error_share = 0.1;
inline constexpr double min_ode_rtol = 1e-12;

// m, h_scale above.
double depth_scale(const SinkingParameters& p, double h0);
// The rtol the ODE rungs run at for `tolerance`, given the options' rtol.
double ode_rtol(const SinkingParameters& p, double h0, double tolerance, double options_rtol);
// 1, of D: the integration error counted for an ODE run at `rtol`.
double ode_error_bound(const SinkingParameters& p, double h0, double rtol);

}  // namespace liquefy::sinking
