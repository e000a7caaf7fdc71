// A ground motion: evenly sampled horizontal acceleration (m/s^2), recorded or synthetic,
// and the operations that make a new motion from one (a time window, a scaling). Pure data
// and arithmetic: io/motion_reader builds one from a file; nothing here reads or writes.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "liquefy/physics/medium.hpp"

namespace liquefy::motion {

// a[i] is the acceleration at t = t0 + i dt. Between samples the acceleration is taken as
// linear (the piecewise-linear interpolant): every integral in this module (velocity,
// displacement, CAV, time above a level) is exact for that interpolant.
struct GroundMotion {
  double dt = 0.0;        // s, sample interval, > 0
  double t0 = 0.0;        // s, time of the first sample (a window keeps the record's own times)
  std::vector<double> a;  // m/s^2, at least 2 samples, all finite

  [[nodiscard]] std::size_t size() const { return a.size(); }
  [[nodiscard]] double time(std::size_t i) const { return t0 + static_cast<double>(i) * dt; }
  [[nodiscard]] double duration() const { return a.empty() ? 0.0 : static_cast<double>(a.size() - 1) * dt; }
};

// Throws ConfigError (key "motion") unless dt > 0 and finite, t0 finite, at least 2 samples,
// every sample finite. Every function below validates its input with it.
void validate(const GroundMotion& m);

// The acceleration of the project's sine shaking x = A sin(2 pi f t) (physics::Shaking):
// a = -A (2 pi f)^2 sin(2 pi f t), sampled at t = 0, dt, ... up to `duration` (the last
// sample at floor(duration / dt) dt, within a rounding of 1e-9 dt). A in m, f in Hz, s.
GroundMotion sine_motion(double amplitude, double frequency, double duration, double dt);
GroundMotion sine_motion(const physics::Shaking& shaking, double duration, double dt);

// The samples with start <= t <= end (times as the record's, t0 + i dt; a bound within 1e-9
// dt of a sample includes it). Throws ConfigError when start >= end, or fewer than 2 samples
// remain.
GroundMotion window(const GroundMotion& m, double start, double end);

// Every sample times `factor` (> 0, finite).
GroundMotion scaled(const GroundMotion& m, double factor);
// Scaled so that its PGA (max |a|) is target_pga_g g (g = 9.81 m/s^2). Throws ConfigError when
// the record is all zeros or the target is not > 0.
GroundMotion scaled_to_pga(const GroundMotion& m, double target_pga_g);

// The window and scaling a user asks of a record (`liquefy motion` flags, a scene's
// [shaking] record keys): one implementation for both. Window first (start/end in the
// record's own times, or D5-95), then the scale or the target PGA, so a target is the PGA of
// the record that is kept.
struct MotionCut {
  std::optional<double> start, end;  // s
  bool d5_95 = false;                // keep the significant duration (intensity.hpp)
  std::optional<double> scale;       // 1, a factor
  std::optional<double> target_pga;  // g
};
struct PreparedMotion {
  GroundMotion motion;
  double factor = 1.0;          // the scale applied (target_pga: target / PGA of the window)
  std::string window = "none";  // none | start-end | d5-95
};
PreparedMotion prepare(const GroundMotion& m, const MotionCut& cut);

}  // namespace liquefy::motion
