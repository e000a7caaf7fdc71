// A time-varying drag for a recorded ground motion, as the sinking models take it: the
// record's time grid and, on each interval [t_k, t_k+1], a mobility factor m_k >= 0 that
// divides the drag coefficient of the record's equivalent sine (the sine of the record's
// PGA and PGV, physics::implied_sine):
//   alpha(t) = alpha_0 / m_k,   alpha_0 = beta g rho_eff t_half(PGV) / ln 2  (eq. t12lettre),
// so that h' = m_k F(h) / alpha_0 (overdamped). m_k = 1 everywhere is the sine model
// exactly; m_k = 0 is a rigid medium on that interval (no sinking; the inertial model's
// velocity is lost there: the grains' friction holds the intruder).
// The laws that compute m_k from a record are in motion/record_law.hpp (they need the
// record's velocity); this header is only what the sinking module consumes. SI units.
#pragma once

#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include "liquefy/physics/medium.hpp"

namespace liquefy::physics {

struct Mobility {
  double t0 = 0.0;             // s, the record's first sample time
  double dt = 0.0;             // s, its sample interval
  std::vector<double> factor;  // 1, m_k on [t0 + k dt, t0 + (k + 1) dt]; size = samples - 1
  std::string law;             // the record law's registry name, for reports
  std::string source;          // the record (file), for reports

  [[nodiscard]] double duration() const { return dt * static_cast<double>(factor.size()); }
  // s, the time with m_k > 0 (the medium fluid, the intruder free to move).
  [[nodiscard]] double fluid_time() const {
    double t = 0.0;
    for (double m : factor) t += m > 0.0 ? dt : 0.0;
    return t;
  }
};

// The time the drag lets pass by t_q: tau(t_q) = integral from 0 to t_q of m(t) dt, t measured
// from the record's first sample (t0 is not subtracted: t_q is the time since shaking
// started), m = 0 after the record. For a drag that only sets the time scale (the overdamped
// and linear models: alpha_0 h' = m(t) F(h)), h under the record at t is h of the record's
// equivalent sine at tau(t): dh / dtau = F(h) / alpha_0. `t` must be increasing; t <= 0 gives 0.
inline std::vector<double> mobile_times(const Mobility& m, const std::vector<double>& t) {
  std::vector<double> out;
  out.reserve(t.size());
  std::size_t k = 0;  // intervals summed into `done`
  double done = 0.0;  // tau(k dt)
  for (double tq : t) {
    if (!(tq > 0.0)) {
      out.push_back(0.0);
      continue;
    }
    while (k < m.factor.size() && static_cast<double>(k + 1) * m.dt <= tq) done += m.factor[k++] * m.dt;
    const double part = k < m.factor.size() ? m.factor[k] * (tq - static_cast<double>(k) * m.dt) : 0.0;
    out.push_back(done + std::max(part, 0.0));
  }
  return out;
}

// The sine an engineer's two numbers imply: x = A sin(w t) with A w^2 = PGA and A w = PGV,
// i.e. A = PGV^2 / PGA, w = PGA / PGV (f = w / 2 pi). PGA in m/s^2, PGV in m/s, both > 0.
inline Shaking implied_sine(double pga, double pgv) {
  Shaking s;
  s.amplitude = pgv * pgv / pga;
  s.frequency = pga / pgv / (2.0 * pi);
  return s;
}

}  // namespace liquefy::physics
