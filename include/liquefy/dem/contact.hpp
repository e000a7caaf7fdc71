// The contact law of the bundled DEM (paper, "Modelling principles"; Cundall & Strack 1979):
// linear spring-dashpot in the normal and the tangential direction of each contact, with
// Coulomb sliding. The same law serves grain-grain and grain-wall contacts (a wall is a
// body of infinite mass that does not rotate). Pure inline kernels: they take the law's
// constants, the contact's geometry and relative velocity, and the contact's tangential
// spring (its history, updated in place) — nothing else.
#pragma once

#include <cmath>

namespace liquefy::dem {

struct ContactLaw {
  double k = 20000.0;  // N/m, normal and tangential spring stiffness
  double nu = 0.3;     // N s/m, normal and tangential dashpot
  double mu = 0.6;     // 1, Coulomb friction coefficient
};

// The force on body i of a contact with body j. n = (nx, ny) is the unit vector from i to j,
// delta > 0 the overlap (m); (vrx, vry) the velocity of i relative to j (m/s); spin the
// contact-point speed from rotation, omega_i r_i + omega_j r_j (m/s). xi (m) is the
// tangential spring's elongation, kept per contact pair across steps.
struct ContactForce {
  double fx = 0.0, fy = 0.0;  // N, force on i (j gets the opposite)
  double ft = 0.0;            // N, tangential component along t = (-ny, nx): torque r ft on both bodies
  double fn = 0.0;            // N, normal component (positive: repulsive)
};

// Normal force k delta + nu delta_dot. Not clipped at zero: the dashpot may pull at the end
// of a contact, which keeps the restitution of a collision exactly
// exp(-pi zeta / sqrt(1 - zeta^2)), zeta = nu / (2 sqrt(k m_eff)).
inline double normal_force(const ContactLaw& law, double delta, double delta_dot) {
  return law.k * delta + law.nu * delta_dot;
}

// Tangential force of the spring-dashpot, -k xi - nu vt, capped at mu max(fn, 0). When the cap
// binds the contact slides, and the spring is rescaled so that it alone would give the
// capped force minus the dashpot part: xi = -(ft + nu vt) / k.
inline double tangential_force(const ContactLaw& law, double fn, double vt, double dt, double& xi) {
  xi += vt * dt;
  double ft = -law.k * xi - law.nu * vt;
  const double cap = law.mu * (fn > 0.0 ? fn : 0.0);
  if (std::abs(ft) > cap) {
    ft = std::copysign(cap, ft);
    xi = -(ft + law.nu * vt) / law.k;
  }
  return ft;
}

inline ContactForce contact_force(const ContactLaw& law, double nx, double ny, double delta, double vrx,
                                  double vry, double spin, double dt, double& xi) {
  const double vn = vrx * nx + vry * ny;  // rate of overlap growth, delta_dot
  const double vt = -vrx * ny + vry * nx + spin;
  ContactForce f;
  f.fn = normal_force(law, delta, vn);
  f.ft = tangential_force(law, f.fn, vt, dt, xi);
  f.fx = -f.fn * nx - f.ft * ny;
  f.fy = -f.fn * ny + f.ft * nx;
  return f;
}

// Restitution of a head-on collision of reduced mass m_eff under this law (1 = elastic),
// and its duration, for the underdamped case zeta < 1; 0 and +inf otherwise.
inline double restitution(const ContactLaw& law, double m_eff) {
  const double zeta = law.nu / (2.0 * std::sqrt(law.k * m_eff));
  return zeta < 1.0 ? std::exp(-3.14159265358979323846 * zeta / std::sqrt(1.0 - zeta * zeta)) : 0.0;
}

}  // namespace liquefy::dem
