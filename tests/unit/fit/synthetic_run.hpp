// Synthetic reference runs for the fitter's tests (unit and slow): a model's chi on the lab
// scene (lab_scene.hpp) at evenly spaced times, plus Gaussian noise of a fixed seed. SI units.
#pragma once

#include <cstdint>
#include <optional>
#include <random>
#include <string>

#include "lab_scene.hpp"
#include "liquefy/core/units.hpp"
#include "liquefy/fit/drag_fit.hpp"
#include "liquefy/physics/drag.hpp"

namespace liquefy::test {

inline constexpr double noise_sd = 0.005;  // 1, on chi: about a DEM run's scatter after smoothing

// The model's chi at `points` times over 6 half-lives of `truth` at `pgv`, plus Gaussian noise
// of s.d. `sd` (RNG seed `seed`). `duration` (s): the run's length instead of 6 half-lives.
inline fit::ReferenceRun synthetic_run(const fit::DragModel& truth, double pgv, sinking::Model model,
                                       std::uint64_t seed, double sd = noise_sd, int points = 201,
                                       double duration = 0.0) {
  analysis::Trajectory t;
  t.source = "synthetic_pgv_" + fmt(pgv) + ".csv";
  t.header.pgv = pgv, t.header.frequency = 2.0, t.header.porosity = 0.355, t.header.h0 = 0.0086;
  const double t_half = physics::half_life(
      {"pgv", truth.constant, truth.pgv_exponent, truth.pgv_reference, std::nullopt, std::nullopt}, pgv);
  const double span = duration > 0.0 ? duration : 6.0 * t_half;
  for (int i = 0; i < points; ++i) t.t.push_back(span * i / (points - 1));
  auto run = fit::make_reference_run(lab_base(), t);
  run.trajectory.chi = fit::model_chi(run, truth, model);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sd);
  for (auto& c : run.trajectory.chi) c += noise(rng);
  run.t_half = t_half;
  return run;
}

}  // namespace liquefy::test
