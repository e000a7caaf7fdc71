// The closed-form overdamped travel time (sphere, box) and the disc's Chebyshev fit: against
// the GSL quadrature of exact_overdamped.cpp, against its own definition dt/dh = alpha / (g F)
// near the cubic's double roots (where the partial fractions' residues blow up), additivity,
// the inverse h(t), and the endpoints (h -> h_eq, h0 = 0, h0 = h_eq).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "liquefy/sinking/exact_overdamped.hpp"
#include "liquefy/sinking/overdamped_travel.hpp"

using namespace liquefy;
using namespace liquefy::sinking;

namespace {

// An overdamped problem of radius r (m) at density ratio rho_B / rho_eff, drag alpha chosen so
// that tau is about a second (its value only scales t).
SinkingParameters round_params(physics::ShapeKind kind, double r, double ratio) {
  SinkingParameters p;
  p.shape = kind == physics::ShapeKind::sphere ? physics::Shape::sphere(r) : physics::Shape::disc(r);
  p.volume = physics::volume(p.shape);
  p.rho_eff = 1500.0;
  p.mass = ratio * p.rho_eff * p.volume;
  // h_eq by bisection on V_im (independent of the code under test), to rounding.
  double lo = 0.0, hi = 2.0 * r;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (physics::immersed_volume(p.shape, mid) * p.rho_eff < p.mass ? lo : hi) = mid;
  }
  p.h_eq = 0.5 * (lo + hi);
  p.beta = physics::waterline_area(p.shape, *p.h_eq);
  p.alpha = p.beta * p.g * p.rho_eff;  // tau = 1 s
  p.tau = 1.0;
  return p;
}

// dt/dh by the definition, s/m.
double slope(const SinkingParameters& p, double h) { return p.alpha / net_force(p, h); }

}  // namespace

TEST(OverdampedTravel, MatchesQuadratureOnSpheresAndDiscs) {
  // The quadrature is good to about 1e-12 relative in t; the closed form to rounding and the
  // disc's fit to 1e-12 of tau: 1e-9 relative (or of tau) leaves a margin of a hundred. Close to
  // h_eq, t(h) is as sensitive to h_eq as tau / |h - h_eq|, and the two codes polish h_eq each
  // their own way: a depth of 1e-14 H (h_eq's rounding) is allowed on top.
  for (auto kind : {physics::ShapeKind::sphere, physics::ShapeKind::disc})
    for (double ratio : {0.05, 0.2, 0.5, 0.8, 0.95})
      for (double f0 : {0.0, 0.3, 1.7}) {  // h0 as a fraction of h_eq: from the surface, below, above
        const auto p = round_params(kind, 0.02, ratio);
        const double h0 = std::min(f0 * *p.h_eq, 0.04);
        const auto tr = OverdampedTravel::make(p, h0);
        ASSERT_TRUE(tr.ok()) << "ratio " << ratio;
        const SinkingProblem pr{Model::overdamped, p};
        for (double frac : {0.1, 0.5, 0.9, 0.999, 1 - 1e-7}) {
          const double h = h0 + frac * (tr.h_end() - h0);
          const double want = overdamped_travel_time(pr, h0, h);
          EXPECT_NEAR(tr.time_to(h), want, 1e-9 * std::max(want, p.tau) + 1e-14 * 0.04 * std::abs(slope(p, h)))
              << physics::shape_names.name(kind) << " ratio " << ratio << " h0 " << h0 << " frac " << frac;
        }
      }
}

TEST(OverdampedTravel, SlopeIsAlphaOverGFNearTheDoubleRoots) {
  // rho_B / rho_eff -> 0 merges e with x1 = 0-, -> 1 merges it with x3 = 2+ (sphere; the
  // disc's f has a triple root at 0 and 2 pi): the residues grow like 1 / (root gap) and a naive
  // sum of logs loses digits in proportion. The central difference of t over a step of 1e-5 of
  // |h - h_eq| is good to about 1e-9 (truncation 1e-10, rounding 1e-10); 1e-7 is the bar.
  for (auto kind : {physics::ShapeKind::sphere, physics::ShapeKind::disc})
    for (double ratio : {1e-6, 1e-3, 0.999, 1 - 1e-6}) {
      const auto p = round_params(kind, 0.5, ratio);
      const auto tr = OverdampedTravel::make(p, 0.0);
      if (kind == physics::ShapeKind::disc && !tr.ok()) continue;  // the fit declines: quadrature answers
      ASSERT_TRUE(tr.ok()) << "sphere ratio " << ratio;
      for (double frac : {0.2, 0.6, 0.99}) {
        const double h = frac * tr.h_end(), d = 1e-5 * (tr.h_end() - h);
        const double fd = (tr.time_to(h + d) - tr.time_to(h - d)) / (2.0 * d);
        EXPECT_NEAR(fd / slope(p, h), 1.0, 1e-7)
            << physics::shape_names.name(kind) << " ratio " << ratio << " frac " << frac;
      }
    }
}

TEST(OverdampedTravel, SphereCloseToDoubleRootsStaysExact) {
  // Near neutral buoyancy e = 2 - d3-ish: t(h) for the sphere has no quadrature reference that
  // holds there, but t is additive along the path: t(h0 -> a) + t(a -> b) = t(h0 -> b), each
  // built from its own start; and h(t(h)) = h. Relative 1e-12 (rounding of a few logs).
  for (double ratio : {1e-9, 1e-4, 1 - 1e-4, 1 - 1e-8}) {
    const auto p = round_params(physics::ShapeKind::sphere, 1.0, ratio);
    const auto from0 = OverdampedTravel::make(p, 0.0);
    ASSERT_TRUE(from0.ok());
    const double a = 0.5 * from0.h_end(), b = from0.h_end() - 1e-3 * from0.h_end();
    const auto froma = OverdampedTravel::make(p, a);
    const double tb = from0.time_to(b);
    EXPECT_NEAR(from0.time_to(a) + froma.time_to(b), tb, 1e-12 * tb) << ratio;
    EXPECT_NEAR(from0.depth_at(tb), b, 1e-12 * b) << ratio;
  }
}

TEST(OverdampedTravel, InverseIsExactAndTheEndpointsHold) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const auto kind = i % 2 ? physics::ShapeKind::sphere : physics::ShapeKind::disc;
    const auto p = round_params(kind, 0.01 + u(rng), 0.02 + 0.96 * u(rng));
    const double H = physics::shape_height(p.shape);
    const double h0 = u(rng) * H;
    const auto tr = OverdampedTravel::make(p, h0);
    ASSERT_TRUE(tr.ok()) << i;
    const double d = std::abs(tr.h_end() - h0);
    for (double frac : {0.01, 0.5, 0.99, 1 - 1e-9}) {
      const double h = h0 + frac * (tr.h_end() - h0);
      // The inverse returns the depth to 1e-12 of the motion and of its distance to h_eq.
      EXPECT_NEAR(tr.depth_at(tr.time_to(h)), h, 1e-12 * d) << i << " frac " << frac;
    }
    // And t -> h -> t on a dense grid of times (Halley's iteration must not stop early where
    // t'' crosses zero): the depth found is the one at t to 1e-13 of the motion.
    for (int k = 1; k <= 60; ++k) {
      const double t = 0.1 * k * p.tau, h = tr.depth_at(t);
      if (std::abs(h - tr.h_end()) < 1e-9 * d) break;
      const double speed = std::abs(net_force(p, h)) / p.alpha;
      EXPECT_NEAR(tr.time_to(h) * speed, t * speed, 1e-13 * d) << i << " t " << t;
    }
    EXPECT_EQ(tr.depth_at(0.0), h0);
    // Far past tau the depth is h_eq: exp(-t / tau) has underflowed or is below rounding.
    EXPECT_NEAR(tr.depth_at(1e4 * p.tau), tr.h_end(), 1e-15 * H) << i;
    // At h_eq itself t is infinite, or (the disc, whose angle has its own rounding) beyond
    // 25 tau, where the remaining motion exp(-25) = 1e-11 is below the depth's resolution.
    EXPECT_GT(tr.time_to(tr.h_end()), 25.0 * p.tau) << i;
    // Monotone in t and never past h_eq.
    double prev = h0;
    for (double t = 0.1; t < 20.0; t *= 1.7) {
      const double h = tr.depth_at(t * p.tau);
      EXPECT_GE((h - prev) * (tr.h_end() - h0), 0.0) << i;
      EXPECT_GE((tr.h_end() - h) * (tr.h_end() - h0), 0.0) << i;
      prev = h;
    }
  }
}

TEST(OverdampedTravel, AtEquilibriumAndWithoutOneIsNotAClosedForm) {
  auto p = round_params(physics::ShapeKind::sphere, 0.02, 0.5);
  const auto rest = OverdampedTravel::make(p, *p.h_eq);
  ASSERT_TRUE(rest.ok());
  EXPECT_EQ(rest.depth_at(10.0), *p.h_eq);
  p.h_eq.reset();  // sinking through: the quadrature's job
  EXPECT_FALSE(OverdampedTravel::make(p, 0.0).ok());
  auto full = round_params(physics::ShapeKind::sphere, 0.02, 0.5);
  full.h_eq = 0.04;  // floating just fully immersed: S(h_eq) = 0, no logarithm
  EXPECT_FALSE(OverdampedTravel::make(full, 0.0).ok());
}

TEST(OverdampedTravel, DiscFitIsSmallOnOrdinaryDensities) {
  // The fit's cost: 16 Chebyshev terms suffice for the bulk of densities.
  for (double ratio : {0.1, 0.3, 0.5, 0.7, 0.9}) {
    const auto p = round_params(physics::ShapeKind::disc, 0.012, ratio);
    const auto tr = OverdampedTravel::make(p, 0.0);
    ASSERT_TRUE(tr.ok());
    EXPECT_LE(tr.terms(), 32) << ratio;
  }
}
