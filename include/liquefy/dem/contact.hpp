// The contact law of the bundled DEM (paper, "Modelling principles"; Cundall & Strack 1979):
// linear spring-dashpot in the normal and the tangential direction of each contact, with
// Coulomb sliding and no cohesion. The same law serves grain-grain and grain-wall contacts
// (a wall is a body of infinite mass that does not rotate). Pure inline kernels: they take
// the law's constants, the contact's geometry, relative velocity and trapezoidal factors,
// and the contact's tangential spring (its history, updated in place) — nothing else.
//
// Time levels. The engine is a leap-frog: positions (hence the overlap and the spring) at
// t_n, velocities at t_{n-1/2}. A dashpot on v_{n-1/2} is first order in dt. Here it acts on
// the full-step velocity v_n = v_{n-1/2} + (dt / 2) f / m_eff of the contact's own force,
// solved per contact (the trapezoidal rule for the dashpot):
//   f = (spring + nu v_{n-1/2}) / (1 + nu dt / (2 m_eff)),
// second order in dt, and stable for one contact up to the spring-only limit
// dt < 2 sqrt(m_eff / k) whatever nu (stability_limit in engine.hpp has the bed's bound).
// The factor 1 / (1 + nu dt / (2 m_eff)) is constant for a pair: the engine computes it
// when the pair enters its list (trapezoid_factor) and passes it in.
#pragma once

#include <cmath>
#include <cstdint>

namespace liquefy::dem {

// Bumped whenever the law or its time discretisation changes what a run computes: packed
// beds and checkpoints made under another version are not reused (DemScene::bed_key).
// 1: unclipped, dashpot on v_{n-1/2}. 2: clipped at zero, trapezoidal dashpot.
inline constexpr std::uint32_t contact_scheme_version = 2;

struct ContactLaw {
  double k = 20000.0;  // N/m, normal and tangential spring stiffness
  double nu = 0.3;     // N s/m, normal and tangential dashpot
  double mu = 0.6;     // 1, Coulomb friction coefficient
};

// 1 / (1 + nu dt / (2 m_eff)) for a contact whose relative motion responds to its force as
// if of mass m_eff: inv_m_eff = 1 / m_eff (1/kg). Normal direction: 1/m_i + 1/m_j. Tangential
// (the contact point, rotation included): 1/m_i + 1/m_j + r_i^2 / I_i + r_j^2 / I_j. A wall
// adds nothing (infinite mass).
inline double trapezoid_factor(const ContactLaw& law, double dt, double inv_m_eff) {
  return 1.0 / (1.0 + 0.5 * law.nu * dt * inv_m_eff);
}

// The two factors of one contact (1): normal and tangential.
struct Trapezoid {
  double n = 1.0, t = 1.0;
};

// The force on body i of a contact with body j. n = (nx, ny) is the unit vector from i to j,
// delta > 0 the overlap (m); (vrx, vry) the velocity of i relative to j at t_{n-1/2} (m/s);
// spin the contact-point speed from rotation, omega_i r_i + omega_j r_j (m/s). xi (m) is the
// tangential spring's elongation, kept per contact pair across steps.
struct ContactForce {
  double fx = 0.0, fy = 0.0;  // N, force on i (j gets the opposite)
  double ft = 0.0;            // N, tangential component along t = (-ny, nx): torque r ft on both bodies
  double fn = 0.0;            // N, normal component (>= 0: repulsive only)
};

// Normal force max(0, k delta + nu delta_dot_n), delta_dot_n the full-step rate of overlap
// growth: (k delta + nu delta_dot_{n-1/2}) x the normal trapezoid factor. Clipped at zero: the
// paper's grains have no cohesion (table tab:ex, c = 0), so the dashpot never pulls two
// separating bodies together; the contact's restitution is then clipped_restitution().
inline double normal_force(const ContactLaw& law, double delta, double delta_dot, double trap_n) {
  const double f = (law.k * delta + law.nu * delta_dot) * trap_n;
  return f > 0.0 ? f : 0.0;
}

// Tangential force of the spring-dashpot, (-k xi - nu vt) x the tangential trapezoid factor,
// with xi first advanced by vt dt (vt at t_{n-1/2}, so xi is at t_n like the positions),
// capped at mu fn (fn >= 0, already clipped). When the cap binds the contact slides, and the
// spring is rescaled so that spring and full-step dashpot together give the capped force:
// -k xi - nu (vt + dt ft / (2 m_eff)) = ft, i.e. xi = -(ft / trap_t + nu vt) / k.
inline double tangential_force(const ContactLaw& law, double fn, double vt, double dt, double trap_t, double& xi) {
  xi += vt * dt;
  double ft = (-law.k * xi - law.nu * vt) * trap_t;
  const double cap = law.mu * (fn > 0.0 ? fn : 0.0);  // fn >= 0 from normal_force; robust to a caller's own
  if (std::abs(ft) > cap) {
    ft = std::copysign(cap, ft);
    xi = -(ft / trap_t + law.nu * vt) / law.k;
  }
  return ft;
}

inline ContactForce contact_force(const ContactLaw& law, double nx, double ny, double delta, double vrx, double vry,
                                  double spin, double dt, const Trapezoid& trap, double& xi) {
  const double vn = vrx * nx + vry * ny;  // rate of overlap growth, delta_dot
  const double vt = -vrx * ny + vry * nx + spin;
  ContactForce f;
  f.fn = normal_force(law, delta, vn, trap.n);
  f.ft = tangential_force(law, f.fn, vt, dt, trap.t, xi);
  f.fx = -f.fn * nx - f.ft * ny;
  f.fy = -f.fn * ny + f.ft * nx;
  return f;
}

// Restitution of a head-on collision of reduced mass m_eff under the clipped law (1 = elastic).
// The overlap obeys m x'' = -k x - nu x' while the force is repulsive; the bodies part when
// the force k x + nu x' reaches zero, i.e. when x'' = 0, while still overlapping (the dashpot
// would pull from there on), and fly apart at the speed they have then. With w0 = sqrt(k/m),
// zeta = nu / (2 sqrt(k m)):
//   zeta < 1: x = (v0/wd) e^{-zeta w0 t} sin(wd t), x'' = 0 first at wd t = 2 acos(zeta), and
//             e = exp(-2 zeta acos(zeta) / sqrt(1 - zeta^2));
//   zeta = 1: x = v0 t e^{-w0 t}, x'' = 0 at w0 t = 2: e = exp(-2);
//   zeta > 1: roots l1 > l2 of l^2 + 2 zeta w0 l + w0^2, x'' = 0 at t = 2 ln(l2/l1) / (l1 - l2),
//             e = (l1 / l2) exp(l1 t).
// (The unclipped law, whose dashpot pulls to the end, gives exp(-pi zeta / sqrt(1 - zeta^2)),
// and 0 from zeta = 1 on; clipping always leaves a rebound.)
inline double clipped_restitution(const ContactLaw& law, double m_eff) {
  const double zeta = law.nu / (2.0 * std::sqrt(law.k * m_eff));
  if (zeta < 1.0 - 1e-9) return std::exp(-2.0 * zeta * std::acos(zeta) / std::sqrt(1.0 - zeta * zeta));
  if (zeta <= 1.0 + 1e-9) return std::exp(-2.0);
  const double s = std::sqrt(zeta * zeta - 1.0);
  const double l1 = -zeta + s, l2 = -zeta - s;  // in units of w0; l2 < l1 < 0
  const double t = 2.0 * std::log(l2 / l1) / (l1 - l2);
  return (l1 / l2) * std::exp(l1 * t);
}

}  // namespace liquefy::dem
