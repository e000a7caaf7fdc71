// GroundMotion: validation, the sine the project's shaking describes, windows and scalings.
#include "liquefy/motion/ground_motion.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "liquefy/core/error.hpp"
#include "liquefy/core/units.hpp"
#include "liquefy/motion/intensity.hpp"

namespace liquefy::motion {

void validate(const GroundMotion& m) {
  if (!(std::isfinite(m.dt) && m.dt > 0.0))
    throw ConfigError("", "motion", "dt = " + fmt(m.dt) + " violates dt > 0 (s, the sample interval)");
  if (!std::isfinite(m.t0)) throw ConfigError("", "motion", "t0 = " + fmt(m.t0) + " is not finite");
  if (m.a.size() < 2)
    throw ConfigError("", "motion", "has " + std::to_string(m.a.size()) + " samples: at least 2 are needed");
  for (std::size_t i = 0; i < m.a.size(); ++i)
    if (!std::isfinite(m.a[i]))
      throw ConfigError("", "motion", "sample " + std::to_string(i) + " (t = " + fmt(m.time(i)) + " s) is not finite");
}

GroundMotion sine_motion(double amplitude, double frequency, double duration, double dt) {
  if (!(std::isfinite(amplitude) && std::isfinite(frequency) && frequency > 0.0))
    throw ConfigError("", "motion", "a sine needs a finite amplitude and a frequency > 0 (Hz)");
  if (!(std::isfinite(duration) && duration > 0.0 && std::isfinite(dt) && dt > 0.0 && dt < duration))
    throw ConfigError("", "motion",
                      "a sine needs 0 < dt < duration (s); got dt = " + fmt(dt) + ", duration = " + fmt(duration));
  const double w = 2.0 * pi * frequency;
  const auto n = static_cast<std::size_t>(std::floor(duration / dt + 1e-9)) + 1;
  GroundMotion m;
  m.dt = dt;
  m.a.resize(n);
  // x = A sin(w t)  =>  a = x'' = -A w^2 sin(w t).
  for (std::size_t i = 0; i < n; ++i) m.a[i] = -amplitude * w * w * std::sin(w * static_cast<double>(i) * dt);
  return m;
}

GroundMotion sine_motion(const physics::Shaking& shaking, double duration, double dt) {
  return sine_motion(shaking.amplitude, shaking.frequency, duration, dt);
}

GroundMotion window(const GroundMotion& m, double start, double end) {
  validate(m);
  if (!(std::isfinite(start) && std::isfinite(end) && start < end))
    throw ConfigError("", "window", "start = " + fmt(start) + " s, end = " + fmt(end) + " s violates start < end");
  const double last = static_cast<double>(m.size() - 1);
  const double first_i = std::max(0.0, std::ceil((start - m.t0) / m.dt - 1e-9));
  const double last_i = std::min(last, std::floor((end - m.t0) / m.dt + 1e-9));
  if (!(last_i >= first_i + 1.0))
    throw ConfigError("", "window",
                      "[" + fmt(start) + ", " + fmt(end) + "] s keeps fewer than 2 samples of the record (" +
                          fmt(m.time(0)) + " to " + fmt(m.time(m.size() - 1)) + " s)");
  const auto i0 = static_cast<std::size_t>(first_i), i1 = static_cast<std::size_t>(last_i);
  GroundMotion out;
  out.dt = m.dt;
  out.t0 = m.time(i0);
  out.a.assign(m.a.begin() + static_cast<std::ptrdiff_t>(i0), m.a.begin() + static_cast<std::ptrdiff_t>(i1) + 1);
  return out;
}

GroundMotion scaled(const GroundMotion& m, double factor) {
  validate(m);
  if (!(std::isfinite(factor) && factor > 0.0))
    throw ConfigError("", "scale", "= " + fmt(factor) + " violates scale > 0 (a finite factor)");
  GroundMotion out = m;
  for (double& x : out.a) x *= factor;
  return out;
}

GroundMotion scaled_to_pga(const GroundMotion& m, double target_pga_g) {
  validate(m);
  if (!(std::isfinite(target_pga_g) && target_pga_g > 0.0))
    throw ConfigError("", "target_pga", "= " + fmt(target_pga_g) + " violates target_pga > 0 (g)");
  double pga = 0.0;
  for (double x : m.a) pga = std::max(pga, std::abs(x));
  if (pga == 0.0) throw ConfigError("", "target_pga", "cannot scale a record whose every sample is 0");
  return scaled(m, target_pga_g * standard_gravity / pga);
}

PreparedMotion prepare(const GroundMotion& m, const MotionCut& cut) {
  PreparedMotion out;
  out.motion = m;
  if (cut.d5_95) {
    const auto d = significant_duration(m);
    out.motion = window(m, d.t_start, d.t_end);
    out.window = "d5-95";
  } else if (cut.start || cut.end) {
    out.motion = window(m, cut.start.value_or(m.time(0)), cut.end.value_or(m.time(m.size() - 1)));
    out.window = "start-end";
  }
  if (cut.scale) {
    out.motion = scaled(out.motion, *cut.scale);
    out.factor = *cut.scale;
  } else if (cut.target_pga) {
    double before = 0.0;
    for (double x : out.motion.a) before = std::max(before, std::abs(x));
    out.motion = scaled_to_pga(out.motion, *cut.target_pga);
    out.factor = *cut.target_pga * standard_gravity / before;
  }
  return out;
}

}  // namespace liquefy::motion
