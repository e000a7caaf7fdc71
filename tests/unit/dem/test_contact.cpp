// The contact kernels of the bundled DEM (dem/contact.hpp) as pure functions, against values
// computed by hand: the normal spring-dashpot, the tangential spring below and at the Coulomb
// cap (with the spring rescaled), no friction under a pulling normal force, the symmetry of
// swapping the two bodies, and the analytic restitution.
#include <gtest/gtest.h>

#include <cmath>

#include "liquefy/dem/contact.hpp"

using namespace liquefy::dem;

namespace {

// The paper's law: k = 20000 N/m, nu = 0.3 N s/m, mu = 0.6.
constexpr ContactLaw paper{20000.0, 0.3, 0.6};

// Round-off allowance for values of order `scale` built from a handful of operations.
double tol(double scale) { return 1e-14 * std::abs(scale); }

}  // namespace

TEST(ContactKernel, NormalForceIsSpringPlusDashpot) {
  // k delta + nu delta_dot = 20000 * 1e-5 + 0.3 * 0.01 = 0.2 + 0.003.
  EXPECT_NEAR(normal_force(paper, 1e-5, 0.01), 0.203, tol(0.203));
  // Separating (delta_dot < 0): the dashpot subtracts, 0.2 - 0.3 * 0.5 = 0.05.
  EXPECT_NEAR(normal_force(paper, 1e-5, -0.5), 0.05, tol(0.2));
  // Not clipped at zero: at the end of a contact the dashpot pulls, 0.2 - 0.3 = -0.1.
  EXPECT_NEAR(normal_force(paper, 1e-5, -1.0), -0.1, tol(0.3));
  EXPECT_EQ(normal_force(paper, 0.0, 0.0), 0.0);
}

TEST(ContactKernel, TangentialBelowTheCapIsSpringDashpotWithSpringIncremented) {
  // xi: 1e-5 + vt dt = 1e-5 + 0.02 * 1e-4 = 1.2e-5;
  // ft = -k xi - nu vt = -20000 * 1.2e-5 - 0.3 * 0.02 = -0.24 - 0.006 = -0.246; cap 0.6 * 1 = 0.6.
  double xi = 1e-5;
  const double ft = tangential_force(paper, 1.0, 0.02, 1e-4, xi);
  EXPECT_NEAR(xi, 1.2e-5, tol(1.2e-5));
  EXPECT_NEAR(ft, -0.246, tol(0.246));

  // Mirror: opposite spring and velocity give the opposite force, still below the cap.
  double xm = -1e-5;
  EXPECT_NEAR(tangential_force(paper, 1.0, -0.02, 1e-4, xm), 0.246, tol(0.246));
  EXPECT_NEAR(xm, -1.2e-5, tol(1.2e-5));

  // Zero velocity: the spring alone, unchanged: -20000 * 2e-6 = -0.04.
  double xs = 2e-6;
  EXPECT_NEAR(tangential_force(paper, 1.0, 0.0, 1e-4, xs), -0.04, tol(0.04));
  EXPECT_EQ(xs, 2e-6);
}

TEST(ContactKernel, TangentialAtTheCapSlidesAndRescalesTheSpring) {
  // Same spring and velocity as above (uncapped -0.246) but fn = 0.1: cap 0.6 * 0.1 = 0.06.
  // ft = -0.06; the spring is rescaled so that -k xi - nu vt = -0.06:
  // xi = -(ft + nu vt) / k = -(-0.06 + 0.006) / 20000 = 2.7e-6.
  const double vt = 0.02;
  double xi = 1e-5;
  const double ft = tangential_force(paper, 0.1, vt, 1e-4, xi);
  EXPECT_NEAR(ft, -0.06, tol(0.06));
  EXPECT_NEAR(std::abs(ft), paper.mu * 0.1, tol(0.06));
  EXPECT_NEAR(xi, 2.7e-6, tol(1e-5));
  EXPECT_NEAR(-paper.k * xi - paper.nu * vt, ft, tol(0.246));

  // The opposite sense: +0.06 and xi = -2.7e-6.
  double xm = -1e-5;
  const double fm = tangential_force(paper, 0.1, -vt, 1e-4, xm);
  EXPECT_NEAR(fm, 0.06, tol(0.06));
  EXPECT_NEAR(xm, -2.7e-6, tol(1e-5));
  EXPECT_NEAR(-paper.k * xm - paper.nu * (-vt), fm, tol(0.246));

  // Sliding keeps sliding: a second step at the same speed starts from the rescaled spring,
  // xi = 2.7e-6 + 2e-6 = 4.7e-6, uncapped -0.094 - 0.006 = -0.1, capped again at -0.06,
  // and xi goes back to 2.7e-6 (steady sliding: the spring does not wind up).
  const double f2 = tangential_force(paper, 0.1, vt, 1e-4, xi);
  EXPECT_NEAR(f2, -0.06, tol(0.06));
  EXPECT_NEAR(xi, 2.7e-6, tol(1e-5));

  // Exactly at the cap it does not slide: uncapped |ft| = 0.04 with cap 0.6 * (0.04/0.6).
  double xe = 2e-6;
  const double fe = tangential_force(paper, 0.04 / 0.6, 0.0, 1e-4, xe);
  EXPECT_NEAR(fe, -0.04, tol(0.04));
  EXPECT_NEAR(xe, 2e-6, tol(2e-6));
}

TEST(ContactKernel, PullingNormalForceGivesNoFriction) {
  // fn < 0 (the dashpot pulling at the end of a contact): cap mu max(fn, 0) = 0, so ft = 0
  // and the spring holds only the dashpot's part: xi = -(0 + nu vt) / k = -0.3 * 0.02 / 20000.
  double xi = 1e-5;
  const double ft = tangential_force(paper, -0.5, 0.02, 1e-4, xi);
  EXPECT_EQ(ft, 0.0);
  EXPECT_NEAR(xi, -3e-7, tol(3e-7));
  // fn = 0 alike.
  double x0 = 1e-5;
  EXPECT_EQ(tangential_force(paper, 0.0, 0.02, 1e-4, x0), 0.0);
  EXPECT_NEAR(x0, -3e-7, tol(3e-7));
  // And through contact_force: a separating contact whose dashpot outweighs its spring,
  // k delta + nu delta_dot = 20000 * 1e-6 - 0.3 * 0.1 = -0.01 < 0, has no tangential force.
  double xc = 5e-6;
  const ContactForce f = contact_force(paper, 1.0, 0.0, 1e-6, -0.1, 0.05, 0.0, 1e-4, xc);
  EXPECT_NEAR(f.fn, -0.01, tol(0.03));
  EXPECT_EQ(f.ft, 0.0);
  EXPECT_NEAR(f.fx, 0.01, tol(0.03));  // -fn nx: the pull draws i toward j
  EXPECT_EQ(f.fy, 0.0);
}

TEST(ContactKernel, ContactForceComposesNormalAndTangential) {
  // n = (0.6, 0.8), delta = 1e-5, v_i - v_j = (0.01, -0.02), spin 0.005, dt 1e-4, xi = 0.
  // delta_dot = vr . n = 0.006 - 0.016 = -0.01;  fn = 0.2 - 0.003 = 0.197.
  // vt = vr . t + spin, t = (-0.8, 0.6): -0.008 - 0.012 + 0.005 = -0.015.
  // xi = -1.5e-6; ft = 20000 * 1.5e-6 + 0.3 * 0.015 = 0.03 + 0.0045 = 0.0345 (cap 0.1182).
  // fx = -fn nx - ft ny = -0.1182 - 0.0276 = -0.1458; fy = -fn ny + ft nx = -0.1576 + 0.0207 = -0.1369.
  double xi = 0.0;
  const ContactForce f = contact_force(paper, 0.6, 0.8, 1e-5, 0.01, -0.02, 0.005, 1e-4, xi);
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
  const ContactForce g = contact_force(paper, 0.0, -1.0, 1e-5, 0.01, 0.0, 0.0, 1e-4, xf);
  EXPECT_NEAR(g.fn, 0.2, tol(0.2));
  EXPECT_NEAR(g.ft, -0.023, tol(0.2));
  EXPECT_NEAR(g.fx, -0.023, tol(0.2));
  EXPECT_NEAR(g.fy, 0.2, tol(0.2));
  // Rolling without slipping on the floor: vx = 0.01 with w r = -0.01 (clockwise) has no
  // contact-point velocity and no tangential force.
  double xr = 0.0;
  const ContactForce rr = contact_force(paper, 0.0, -1.0, 1e-5, 0.01, 0.0, -0.01, 1e-4, xr);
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
      {0.6, 0.8, 1e-5, 0.01, -0.02, 0.005, 0.0},     // below the cap
      {-s, s, 2e-5, 0.3, 0.1, -0.2, 1e-6},          // at the cap
      {0.28, -0.96, 1e-6, 0.05, 0.4, 0.01, -2e-6},  // pulling: no friction
  };
  for (const Case& c : cases) {
    double xi_ij = c.xi0, xi_ji = c.xi0;
    const ContactForce a = contact_force(paper, c.nx, c.ny, c.delta, c.vrx, c.vry, c.spin, 1e-4, xi_ij);
    const ContactForce b = contact_force(paper, -c.nx, -c.ny, c.delta, -c.vrx, -c.vry, c.spin, 1e-4, xi_ji);
    const double scale = std::abs(a.fn) + std::abs(a.ft);
    EXPECT_NEAR(b.fx, -a.fx, tol(scale));
    EXPECT_NEAR(b.fy, -a.fy, tol(scale));
    EXPECT_NEAR(b.fn, a.fn, tol(scale));
    EXPECT_NEAR(b.ft, a.ft, tol(scale));  // torque r ft on both bodies: the same from either side
    EXPECT_NEAR(xi_ji, xi_ij, tol(std::abs(xi_ij) + 1e-6));
  }
}

TEST(ContactKernel, RestitutionFormula) {
  // k = 10000 N/m, m_eff = 1e-4 kg: sqrt(k m) = 1, zeta = nu / 2.
  // zeta = 0.2: e = exp(-0.2 pi / sqrt(0.96)) = 0.526620599330303.
  EXPECT_NEAR(restitution({10000.0, 0.4, 0.6}, 1e-4), 0.526620599330303, 1e-14);
  // zeta = 0.6: sqrt(1 - 0.36) = 0.8, e = exp(-0.75 pi) = 0.09478022484215486.
  EXPECT_NEAR(restitution({10000.0, 1.2, 0.6}, 1e-4), 0.09478022484215486, 1e-14);
  // No dashpot: elastic. Critically damped or more: no rebound.
  EXPECT_EQ(restitution({10000.0, 0.0, 0.6}, 1e-4), 1.0);
  EXPECT_EQ(restitution({10000.0, 2.0, 0.6}, 1e-4), 0.0);
  EXPECT_EQ(restitution({10000.0, 5.0, 0.6}, 1e-4), 0.0);
}
