// Integration of the piecewise-linear acceleration and the linear-in-velocity baseline
// correction (baseline.hpp says which and why).
#include "liquefy/motion/baseline.hpp"

namespace liquefy::motion {

Integrated integrate(const std::vector<double>& a, double dt, double v0, double d0) {
  Integrated r;
  r.v.resize(a.size());
  r.d.resize(a.size());
  if (a.empty()) return r;
  r.v[0] = v0;
  r.d[0] = d0;
  for (std::size_t i = 0; i + 1 < a.size(); ++i) {
    // Exact for a linear between a_i and a_{i+1} over the step.
    r.v[i + 1] = r.v[i] + dt * 0.5 * (a[i] + a[i + 1]);
    r.d[i + 1] = r.d[i] + dt * r.v[i] + dt * dt * (a[i] / 3.0 + a[i + 1] / 6.0);
  }
  return r;
}

CorrectedMotion baseline_correct(const GroundMotion& m) {
  validate(m);
  const auto raw = integrate(m.a, m.dt);
  // Weighted least squares of v = c0 + c1 tau (tau = t - t0), trapezoid weights. The sums are
  // taken about the weighted mean time, so the 2x2 system stays well conditioned for long records.
  const std::size_t n = m.size();
  const auto weight = [&](std::size_t i) { return (i == 0 || i + 1 == n) ? 0.5 * m.dt : m.dt; };
  double s = 0.0, st = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    s += weight(i);
    st += weight(i) * static_cast<double>(i) * m.dt;
  }
  const double tau_mean = st / s;
  double stt = 0.0, sv = 0.0, stv = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double u = static_cast<double>(i) * m.dt - tau_mean;
    stt += weight(i) * u * u;
    sv += weight(i) * raw.v[i];
    stv += weight(i) * u * raw.v[i];
  }
  const double c1 = stv / stt;               // slope: the acceleration offset
  const double c0 = sv / s - c1 * tau_mean;  // the line at tau = 0
  CorrectedMotion c;
  c.motion = m;
  for (double& x : c.motion.a) x -= c1;
  c.acceleration_offset = c1;
  c.initial_velocity = -c0;
  auto vd = integrate(c.motion.a, m.dt, -c0, 0.0);
  c.v = std::move(vd.v);
  c.d = std::move(vd.d);
  return c;
}

}  // namespace liquefy::motion
