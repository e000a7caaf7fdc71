// The contact kernels of the bundled DEM (dem/contact.hpp) as pure functions, against values
// computed by hand: the normal spring-dashpot clipped at zero (no cohesion), the trapezoid
// factor, the tangential spring below and at the Coulomb cap (with the spring rescaled), no
// force at all where the dashpot would pull, the symmetry of swapping the two bodies, and
// the clipped law's restitution, by formula and by a fine integration.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "liquefy/dem/contact.hpp"

using namespace liquefy::dem;

namespace {

// The paper's law: k = 20000 N/m, nu = 0.3 N s/m, mu = 0.6.
constexpr ContactLaw paper{20000.0, 0.3, 0.6};

// Round-off allowance for values of order `scale` built from a handful of operations.
double tol(double scale) { return 1e-14 * std::abs(scale); }

}  // namespace

TEST(ContactKernel, NormalForceIsSpringPlusDashpotClippedAtZero) {
  // k delta + nu delta_dot = 20000 * 1e-5 + 0.3 * 0.01 = 0.2 + 0.003 (factor 1: no trapezoid).
  EXPECT_NEAR(normal_force(paper, 1e-5, 0.01, 1.0), 0.203, tol(0.203));
  // Separating (delta_dot < 0): the dashpot subtracts, 0.2 - 0.3 * 0.5 = 0.05.
  EXPECT_NEAR(normal_force(paper, 1e-5, -0.5, 1.0), 0.05, tol(0.2));
  // No cohesion: 0.2 - 0.3 = -0.1 would pull; the force is clipped at zero instead.
  EXPECT_EQ(normal_force(paper, 1e-5, -1.0, 1.0), 0.0);
  EXPECT_EQ(normal_force(paper, 0.0, 0.0, 1.0), 0.0);
  // The trapezoid factor scales spring and dashpot alike: 0.203 x 2/3.
  EXPECT_NEAR(normal_force(paper, 1e-5, 0.01, 2.0 / 3.0), 0.203 * 2.0 / 3.0, tol(0.203));
}

TEST(ContactKernel, TrapezoidFactorPutsTheDashpotOnTheFullStepVelocity) {
  // 1 / (1 + nu dt / (2 m_eff)): nu = 0.3, dt = 1e-4, 1/m_eff = 1e5/3 -> 1 / (1 + 0.5) = 2/3.
  const double f = trapezoid_factor(paper, 1e-4, 1e5 / 3.0);
  EXPECT_NEAR(f, 2.0 / 3.0, 1e-15);
  // What it means: the force it gives equals spring + dashpot on the full-step velocity
  // v_n = v_{n-1/2} - (dt / 2) fn / m_eff (the force slows the approach). delta = 1e-5,
  // v_{n-1/2} = 0.01: fn = 0.203 * 2/3 = 0.135333..., v_n = 0.01 - 0.5e-4 * 0.13533 * 1e5/3
  // = 0.01 - 0.2255556 = -0.2155556 (the overlap already shrinks at t_n), and
  // k delta + nu v_n = 0.2 - 0.0646667 = 0.1353333.
  const double fn = normal_force(paper, 1e-5, 0.01, f);
  const double v_full = 0.01 - 0.5 * 1e-4 * fn * 1e5 / 3.0;
  EXPECT_NEAR(fn, paper.k * 1e-5 + paper.nu * v_full, tol(0.2));
  // A wall or a body infinitely heavy on both sides: no correction.
  EXPECT_EQ(trapezoid_factor(paper, 1e-4, 0.0), 1.0);
}

TEST(ContactKernel, TangentialBelowTheCapIsSpringDashpotWithSpringIncremented) {
  // xi: 1e-5 + vt dt = 1e-5 + 0.02 * 1e-4 = 1.2e-5;
  // ft = -k xi - nu vt = -20000 * 1.2e-5 - 0.3 * 0.02 = -0.24 - 0.006 = -0.246; cap 0.6 * 1 = 0.6.
  double xi = 1e-5;
  const double ft = tangential_force(paper, 1.0, 0.02, 1e-4, 1.0, xi);
  EXPECT_NEAR(xi, 1.2e-5, tol(1.2e-5));
  EXPECT_NEAR(ft, -0.246, tol(0.246));
  // With a trapezoid factor 0.5 (nu dt / (2 m_t) = 1) spring and dashpot are halved: -0.123.
  double xh = 1e-5;
  EXPECT_NEAR(tangential_force(paper, 1.0, 0.02, 1e-4, 0.5, xh), -0.123, tol(0.246));
  EXPECT_NEAR(xh, 1.2e-5, tol(1.2e-5));

  // Mirror: opposite spring and velocity give the opposite force, still below the cap.
  double xm = -1e-5;
  EXPECT_NEAR(tangential_force(paper, 1.0, -0.02, 1e-4, 1.0, xm), 0.246, tol(0.246));
  EXPECT_NEAR(xm, -1.2e-5, tol(1.2e-5));

  // Zero velocity: the spring alone, unchanged: -20000 * 2e-6 = -0.04.
  double xs = 2e-6;
  EXPECT_NEAR(tangential_force(paper, 1.0, 0.0, 1e-4, 1.0, xs), -0.04, tol(0.04));
  EXPECT_EQ(xs, 2e-6);
}

TEST(ContactKernel, TangentialAtTheCapSlidesAndRescalesTheSpring) {
  // Same spring and velocity as above (uncapped -0.246) but fn = 0.1: cap 0.6 * 0.1 = 0.06.
  // ft = -0.06; the spring is rescaled so that -k xi - nu vt = -0.06:
  // xi = -(ft + nu vt) / k = -(-0.06 + 0.006) / 20000 = 2.7e-6.
  const double vt = 0.02;
  double xi = 1e-5;
  const double ft = tangential_force(paper, 0.1, vt, 1e-4, 1.0, xi);
  EXPECT_NEAR(ft, -0.06, tol(0.06));
  EXPECT_NEAR(std::abs(ft), paper.mu * 0.1, tol(0.06));
  EXPECT_NEAR(xi, 2.7e-6, tol(1e-5));
  EXPECT_NEAR(-paper.k * xi - paper.nu * vt, ft, tol(0.246));

  // The opposite sense: +0.06 and xi = -2.7e-6.
  double xm = -1e-5;
  const double fm = tangential_force(paper, 0.1, -vt, 1e-4, 1.0, xm);
  EXPECT_NEAR(fm, 0.06, tol(0.06));
  EXPECT_NEAR(xm, -2.7e-6, tol(1e-5));
  EXPECT_NEAR(-paper.k * xm - paper.nu * (-vt), fm, tol(0.246));

  // Sliding keeps sliding: a second step at the same speed starts from the rescaled spring,
  // xi = 2.7e-6 + 2e-6 = 4.7e-6, uncapped -0.094 - 0.006 = -0.1, capped again at -0.06,
  // and xi goes back to 2.7e-6 (steady sliding: the spring does not wind up).
  const double f2 = tangential_force(paper, 0.1, vt, 1e-4, 1.0, xi);
  EXPECT_NEAR(f2, -0.06, tol(0.06));
  EXPECT_NEAR(xi, 2.7e-6, tol(1e-5));

  // Exactly at the cap it does not slide: uncapped |ft| = 0.04 with cap 0.6 * (0.04/0.6).
  double xe = 2e-6;
  const double fe = tangential_force(paper, 0.04 / 0.6, 0.0, 1e-4, 1.0, xe);
  EXPECT_NEAR(fe, -0.04, tol(0.04));
  EXPECT_NEAR(xe, 2e-6, tol(2e-6));

  // With the trapezoid factor 0.5 the rescaled spring includes the dashpot's full-step
  // velocity: xi = -(ft / 0.5 + nu vt) / k = -(-0.12 + 0.006) / 20000 = 5.7e-6. Check: the
  // full-step vt_n = vt + (dt / 2) ft / m_t = 0.02 + (1 / nu) (-0.06) = -0.18 (nu dt / (2 m_t)
  // = 1), and -k xi - nu vt_n = -0.114 + 0.054 = -0.06, the capped force.
  double xt = 1e-5;
  const double ftt = tangential_force(paper, 0.1, vt, 1e-4, 0.5, xt);
  EXPECT_NEAR(ftt, -0.06, tol(0.06));
  EXPECT_NEAR(xt, 5.7e-6, tol(1e-5));
  EXPECT_NEAR(-paper.k * xt - paper.nu * (vt + ftt / paper.nu), ftt, tol(0.246));
}

TEST(ContactKernel, SeparatingContactWhoseDashpotWouldPullHasNoForceAtAll) {
  // fn = 0 (clipped): cap mu 0 = 0, so ft = 0 and the spring holds only the dashpot's part:
  // xi = -(0 + nu vt) / k = -0.3 * 0.02 / 20000.
  double x0 = 1e-5;
  EXPECT_EQ(tangential_force(paper, 0.0, 0.02, 1e-4, 1.0, x0), 0.0);
  EXPECT_NEAR(x0, -3e-7, tol(3e-7));
  // Through contact_force: a separating contact whose dashpot outweighs its spring,
  // k delta + nu delta_dot = 20000 * 1e-6 - 0.3 * 0.1 = -0.01 < 0: no pull (the unclipped
  // law pulled with 0.01 N here, ten thousand times a paper grain's submerged weight) and
  // no friction; vt = vry nx = 0.05, xi = -0.3 * 0.05 / 20000 = -7.5e-7.
  double xc = 5e-6;
  const ContactForce f = contact_force(paper, 1.0, 0.0, 1e-6, -0.1, 0.05, 0.0, 1e-4, Trapezoid{}, xc);
  EXPECT_EQ(f.fn, 0.0);
  EXPECT_EQ(f.ft, 0.0);
  EXPECT_EQ(f.fx, 0.0);
  EXPECT_EQ(f.fy, 0.0);
  EXPECT_NEAR(xc, -7.5e-7, tol(7.5e-7));
}

TEST(ContactKernel, ContactForceComposesNormalAndTangential) {
  // n = (0.6, 0.8), delta = 1e-5, v_i - v_j = (0.01, -0.02), spin 0.005, dt 1e-4, xi = 0.
  // delta_dot = vr . n = 0.006 - 0.016 = -0.01;  fn = 0.2 - 0.003 = 0.197.
  // vt = vr . t + spin, t = (-0.8, 0.6): -0.008 - 0.012 + 0.005 = -0.015.
  // xi = -1.5e-6; ft = 20000 * 1.5e-6 + 0.3 * 0.015 = 0.03 + 0.0045 = 0.0345 (cap 0.1182).
  // fx = -fn nx - ft ny = -0.1182 - 0.0276 = -0.1458; fy = -fn ny + ft nx = -0.1576 + 0.0207 = -0.1369.
  double xi = 0.0;
  const ContactForce f = contact_force(paper, 0.6, 0.8, 1e-5, 0.01, -0.02, 0.005, 1e-4, Trapezoid{}, xi);
  EXPECT_NEAR(f.fn, 0.197, tol(0.2));
  EXPECT_NEAR(f.ft, 0.0345, tol(0.2));
  EXPECT_NEAR(xi, -1.5e-6, tol(1.5e-6));
  EXPECT_NEAR(f.fx, -0.1458, tol(0.2));
  EXPECT_NEAR(f.fy, -0.1369, tol(0.2));
  // The force is fn along -n plus ft along t.
  EXPECT_NEAR(-(f.fx * 0.6 + f.fy * 0.8), f.fn, tol(0.2));
  EXPECT_NEAR(-f.fx * 0.8 + f.fy * 0.6, f.ft, tol(0.2));

  // A floor contact (n = (0, -1) from the grain to the wall): a grain moving right at 0.01
  // on a floor at rest, not spinning: vt = -vrx ny = 0.01, spring -20000 * 1e-6 = -0.02,
  // dashpot -0.003: ft = -0.023 (cap 0.6 * 0.2 = 0.12), fx = -ft ny = ft: friction opposes
  // the sliding; fy = fn = 0.2 pushes the grain up.
  double xf = 0.0;
  const ContactForce g = contact_force(paper, 0.0, -1.0, 1e-5, 0.01, 0.0, 0.0, 1e-4, Trapezoid{}, xf);
  EXPECT_NEAR(g.fn, 0.2, tol(0.2));
  EXPECT_NEAR(g.ft, -0.023, tol(0.2));
  EXPECT_NEAR(g.fx, -0.023, tol(0.2));
  EXPECT_NEAR(g.fy, 0.2, tol(0.2));
  // Rolling without slipping on the floor: vx = 0.01 with w r = -0.01 (clockwise) has no
  // contact-point velocity and no tangential force.
  double xr = 0.0;
  const ContactForce rr = contact_force(paper, 0.0, -1.0, 1e-5, 0.01, 0.0, -0.01, 1e-4, Trapezoid{}, xr);
  EXPECT_EQ(rr.ft, 0.0);
  EXPECT_EQ(xr, 0.0);
}

TEST(ContactKernel, SwappingTheBodiesGivesTheOppositeForceAndTheSameTorque) {
  // i <-> j: n -> -n, v_i - v_j -> its negative, spin w_i r_i + w_j r_j unchanged.
  struct Case {
    double nx, ny, delta, vrx, vry, spin, xi0;
  };
  const double s = std::sqrt(0.5);
  const Case cases[] = {
      {0.6, 0.8, 1e-5, 0.01, -0.02, 0.005, 0.0},    // below the cap
      {-s, s, 2e-5, 0.3, 0.1, -0.2, 1e-6},          // at the cap
      {0.28, -0.96, 1e-6, 0.05, 0.4, 0.01, -2e-6},  // would pull: no force
  };
  for (const Case& c : cases) {
    double xi_ij = c.xi0, xi_ji = c.xi0;
    const Trapezoid trap{0.8, 0.6};  // a pair's factors are the same from either side
    const ContactForce a = contact_force(paper, c.nx, c.ny, c.delta, c.vrx, c.vry, c.spin, 1e-4, trap, xi_ij);
    const ContactForce b = contact_force(paper, -c.nx, -c.ny, c.delta, -c.vrx, -c.vry, c.spin, 1e-4, trap, xi_ji);
    const double scale = std::abs(a.fn) + std::abs(a.ft);
    EXPECT_NEAR(b.fx, -a.fx, tol(scale));
    EXPECT_NEAR(b.fy, -a.fy, tol(scale));
    EXPECT_NEAR(b.fn, a.fn, tol(scale));
    EXPECT_NEAR(b.ft, a.ft, tol(scale));  // torque r ft on both bodies: the same from either side
    EXPECT_NEAR(xi_ji, xi_ij, tol(std::abs(xi_ij) + 1e-6));
  }
}

TEST(ContactKernel, ClippedRestitutionFormula) {
  // k = 10000 N/m, m_eff = 1e-4 kg: w0 = 1e4 /s, zeta = nu / 2.
  // zeta = 0.6: sqrt(1 - 0.36) = 0.8, acos(0.6) = 0.9272952180016122,
  // e = exp(-2 * 0.6 * 0.92729521800 / 0.8) = exp(-1.390942827) = 0.24884058037839554
  // (the unclipped law's exp(-0.75 pi) = 0.0948: clipping drops the dashpot's pull).
  EXPECT_NEAR(clipped_restitution({10000.0, 1.2, 0.6}, 1e-4), 0.24884058037839554, 1e-14);
  // zeta = 0.2: exp(-0.4 * 1.3694384060045657 / 0.9797958971132712) = 0.5717400275847768.
  EXPECT_NEAR(clipped_restitution({10000.0, 0.4, 0.6}, 1e-4), 0.5717400275847768, 1e-14);
  // No dashpot: elastic. Critical damping: exp(-2), continuous from both sides.
  EXPECT_EQ(clipped_restitution({10000.0, 0.0, 0.6}, 1e-4), 1.0);
  EXPECT_NEAR(clipped_restitution({10000.0, 2.0, 0.6}, 1e-4), std::exp(-2.0), 1e-14);
  EXPECT_NEAR(clipped_restitution({10000.0, 2.0 * (1.0 - 1e-6), 0.6}, 1e-4), std::exp(-2.0), 1e-6);
  EXPECT_NEAR(clipped_restitution({10000.0, 2.0 * (1.0 + 1e-6), 0.6}, 1e-4), std::exp(-2.0), 1e-6);
  // zeta = 2.5: l = -2.5 +- sqrt(5.25) = -0.2087122, -4.7912878; t = 2 ln(l2 / l1) / (l1 - l2)
  // = 1.3802; e = (l1 / l2) exp(l1 t) = 0.03274397710007292: overdamped grains still part.
  EXPECT_NEAR(clipped_restitution({10000.0, 5.0, 0.6}, 1e-4), 0.03274397710007292, 1e-14);
}

namespace {

// The clipped collision integrated independently of the formula: m x'' = -max(0, k x + nu x')
// from x = 0, x' = 1 by classical RK4 at 1e-5 of the natural period until the force
// vanishes (then the bodies fly apart at x'): returns -x' at that moment.
double integrated_restitution(double zeta) {
  const double w0 = 1.0, nu = 2.0 * zeta;  // k = m = 1
  auto acc = [&](double x, double v) { return -std::max(0.0, w0 * w0 * x + nu * v); };
  double x = 0.0, v = 1.0;
  const double h = 2.0 * 3.14159265358979 * 1e-5;
  for (long s = 0; s < 10000000; ++s) {
    const double k1x = v, k1v = acc(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
    x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    if (v < 0.0 && w0 * w0 * x + nu * v <= 0.0) return -v;
  }
  return NAN;
}

}  // namespace

TEST(ContactKernel, ClippedRestitutionMatchesAFineIntegration) {
  // The kink of max(0, .) at the end costs RK4 its order: one step of error h^2 ~ 4e-9.
  for (double zeta : {0.05, 0.3, 0.6, 0.9, 1.0, 1.5, 3.0}) {
    const double e = clipped_restitution({1.0, 2.0 * zeta, 0.6}, 1.0);
    EXPECT_NEAR(integrated_restitution(zeta), e, 1e-7) << "zeta " << zeta;
  }
}
