// Velocity and displacement of a ground motion, with a baseline correction: a record's raw
// double integral drifts (an offset of a few 1e-4 g integrates to metres), so PGV and PGD
// are taken from a corrected integration.
//
// The correction (linear-in-velocity, as in Boore 2001, "Effect of baseline corrections on
// displacements and response spectra", the simplest of the standard ones): integrate a from
// rest, fit a straight line v_fit = c0 + c1 t to that velocity by least squares over time,
// and remove it. The corrected motion is a_c = a - c1 with initial velocity v(0) = -c0: a
// constant acceleration offset and an initial velocity, nothing else, so a_c, v_c and d_c
// stay exact integrals of one another. Its velocity has zero mean over the record, so the
// displacement returns to (about) its start at the end.
// For a sine x = A sin(wt) sampled over whole periods the fitted line is v_fit = -A w: the
// correction restores v = A w cos(wt) and d = A sin(wt) exactly (see tests/unit/motion).
#pragma once

#include <vector>

#include "liquefy/motion/ground_motion.hpp"

namespace liquefy::motion {

// v and d of the piecewise-linear acceleration a, from v(t0) = v0 and d(t0) = d0, exact for
// that interpolant: v_{i+1} = v_i + dt (a_i + a_{i+1}) / 2,
// d_{i+1} = d_i + dt v_i + dt^2 (a_i / 3 + a_{i+1} / 6).
struct Integrated {
  std::vector<double> v;  // m/s
  std::vector<double> d;  // m
};
Integrated integrate(const std::vector<double>& a, double dt, double v0 = 0.0, double d0 = 0.0);

struct CorrectedMotion {
  GroundMotion motion;               // the corrected acceleration a_c = a - acceleration_offset
  std::vector<double> v;             // m/s, v_c
  std::vector<double> d;             // m, d_c, from d(t0) = 0
  double acceleration_offset = 0.0;  // m/s^2, c1: removed from every sample
  double initial_velocity = 0.0;     // m/s, -c0: v_c(t0)
};

// The linear-in-velocity correction above. The least-squares fit weighs each sample by its
// trapezoid weight (dt, dt/2 at both ends), i.e. it fits the line over time rather than over
// samples, so it does not depend on the sampling.
CorrectedMotion baseline_correct(const GroundMotion& m);

}  // namespace liquefy::motion
