// The bundled DEM engine against analytic cases (issue 3, "Trust"): a grain at rest on the
// floor, head-on restitution and momentum, stick and slip on a shaken floor (the threshold
// mechanism), Archimedes flotation, second-order energy conservation, instability caught,
// bitwise checkpoints and determinism, and a small packed bed's porosity.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "liquefy/core/units.hpp"
#include "liquefy/dem/bed.hpp"
#include "liquefy/dem/engine.hpp"
#include "liquefy/physics/isostasy.hpp"
#include "liquefy/physics/shape.hpp"

using namespace liquefy;
using namespace liquefy::dem;

namespace {

// The paper's grain: r = 2 mm, rho = 1050, l = 0.1 r = 2e-4 m: m = 2.64e-6 kg; the paper's law.
constexpr double r0 = 0.002, rho0 = 1050.0, l0 = 2e-4;
constexpr ContactLaw paper_law{20000.0, 0.3, 0.6};

double grain_mass(double r = r0, double rho = rho0) { return rho * pi * r * r * l0; }

// A dry engine with nothing but what each test turns on.
EngineConfig bare(const ContactLaw& law, double dt) {
  EngineConfig c;
  c.law = law;
  c.dt = dt;
  c.thickness = l0;
  c.box.lateral_walls = false;
  c.box.floor = false;
  c.threads = 1;
  return c;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

// a. At rest on the floor the spring carries the weight. The trapezoidal dashpot reads the
// full-step velocity as v_{n-1/2} - (dt / 2) fn / m_eff, the contact's own force only: at rest
// that is -(dt / 2) g, a phantom separation speed, so the spring settles at the overlap
// m g (1 + nu dt / (2 m)) / k (contact.hpp): the force is exact, the overlap first order in
// dt, 3.2 % long here (11 % for a paper grain pair at 1e-6 s; 1e-9 m against r = 2e-3 m).
TEST(DemAnalytic, GrainAtRestOnTheFloorHasOverlapMgOverKTrapezoidal) {
  const double m = grain_mass();
  const double tc = std::sqrt(m / paper_law.k);  // 1.15e-5 s
  EngineConfig c = bare(paper_law, tc / 20.0);
  c.box.floor = true;
  Particles p;
  p.add(0.01, 1.5 * r0, r0, rho0, l0);  // dropped from 1 mm: hits at 0.14 m/s
  Engine e(c, p);
  // Falling 1 mm takes 14 ms; the contact's zeta = 0.65 damps it in a few contact times.
  ASSERT_FALSE(e.advance(static_cast<long>(0.05 / c.dt)));
  const auto& q = e.particles();
  const double delta = q.r[0] - q.y[0];
  const double expected = m * c.gravity / (paper_law.k * trapezoid_factor(paper_law, c.dt, 1.0 / m));  // 1.34e-9 m
  // What is left of the motion: an oscillation of velocity amplitude |v| has a position
  // amplitude |v| sqrt(m/k), and its dashpot force nu |v| offsets the spring by nu |v| / k;
  // on top, the overlap r - y is known only to an ulp of y (4e-19 m).
  const double v = std::hypot(q.vy[0], q.vx[0]);
  const double ulp = std::nextafter(q.y[0], 1.0) - q.y[0];
  const double bound = v * (tc + paper_law.nu / paper_law.k) + 4.0 * ulp;
  std::printf("[rest] delta = %.9e expected %.9e rel err %.3e (m g / k: %.3e), |v| = %.3e, bound %.3e\n", delta,
              expected, delta / expected - 1.0, delta * paper_law.k / (m * c.gravity) - 1.0, v, bound);
  EXPECT_LT(v, 1e-12);
  EXPECT_NEAR(delta, expected, bound);
  EXPECT_NEAR(q.x[0], 0.01, 1e-15);  // nothing pushes it sideways
}

namespace {

struct Collision {
  double restitution = 0.0;     // measured: -(relative normal velocity after) / (before)
  double momentum_error = 0.0;  // |p_after - p_before| / (m |v_rel|)
};

// A head-on collision, gravity off, no friction involved: two equal grains along x (grain 0
// at +0.1 m/s, grain 1 at -0.05 m/s: a net momentum, so its conservation means something),
// or one grain at -0.1 m/s onto the floor. The bodies start `phase` of one step's approach
// short of touching (plus whole steps), so that phases spread over [0, 1) sample where in
// its step the contact begins.
Collision collide(const ContactLaw& law, double dt, double phase, bool floor) {
  const double m = grain_mass();
  EngineConfig c = bare(law, dt);
  c.gravity = 0.0;
  c.box.floor = floor;
  Particles p;
  const double v_rel0 = floor ? 0.1 : 0.15;
  const double gap = v_rel0 * dt * (10.0 + phase);
  if (floor) {
    p.add(0.01, r0 + gap, r0, rho0, l0);
    p.vy[0] = -0.1;
  } else {
    p.add(0.01, 0.01, r0, rho0, l0);
    p.add(0.01 + 2.0 * r0 + gap, 0.01, r0, rho0, l0);
    p.vx[0] = 0.1;
    p.vx[1] = -0.05;
  }
  const double p0 = m * (p.vx[0] + (floor ? 0.0 : p.vx[1]));
  Engine e(c, p);
  const auto& q = e.particles();
  auto touching = [&] { return floor ? q.y[0] < r0 : q.x[1] - q.x[0] < 2.0 * r0; };
  bool touched = false;
  for (long s = 0; s < 1000000; ++s) {
    EXPECT_FALSE(e.advance(1));
    if (touching()) touched = true;
    if (touched && !touching()) break;
  }
  EXPECT_TRUE(touched);
  EXPECT_FALSE(e.advance(10));  // apart: nothing acts any more
  Collision out;
  out.restitution = floor ? q.vy[0] / 0.1 : -(q.vx[0] - q.vx[1]) / v_rel0;
  if (!floor) out.momentum_error = std::abs(q.m[0] * q.vx[0] + q.m[1] * q.vx[1] - p0) / (m * v_rel0);
  EXPECT_EQ(floor ? q.vx[0] : q.vy[0], 0.0);
  EXPECT_EQ(q.w[0], 0.0);  // head on: no tangential force, no spin
  return out;
}

// The restitution error against dt at `zeta` of the contact's reduced mass: the mean over
// 16 phases of where the contact begins in its step, and the largest single error.
struct RestitutionErrors {
  std::vector<double> mean, worst;
  double momentum = 0.0;
};
RestitutionErrors restitution_errors(double zeta, bool floor, const std::vector<double>& steps_per_tc) {
  const double m_eff = floor ? grain_mass() : 0.5 * grain_mass();
  ContactLaw law = paper_law;
  law.nu = 2.0 * zeta * std::sqrt(law.k * m_eff);
  const double tc = std::sqrt(m_eff / law.k), e_exact = clipped_restitution(law, m_eff);
  RestitutionErrors out;
  for (double n : steps_per_tc) {
    double sum = 0.0, worst = 0.0;
    constexpr int phases = 16;
    for (int k = 0; k < phases; ++k) {
      const Collision col = collide(law, tc / n, (k + 0.5) / phases, floor);
      sum += col.restitution - e_exact;
      worst = std::max(worst, std::abs(col.restitution - e_exact));
      out.momentum = std::max(out.momentum, col.momentum_error);
    }
    out.mean.push_back(std::abs(sum / phases));
    out.worst.push_back(worst);
  }
  return out;
}

}  // namespace

// b. Restitution and momentum of head-on impacts, grain on grain and grain on the floor,
// against the clipped law's closed form (contact.hpp). With the dashpot on the full-step
// velocity (trapezoidal) the integration is second order; what is left at first order is
// where in its step the contact begins: the normal force jumps to nu v0 there, and the
// leap-frog samples it at a step, so one collision's error is O(dt) with a sign that depends
// on that phase. Averaged over phases it cancels, and the mean error falls 4x per halving of
// dt (a table over 4 steps, in the output). Asserted: order 2 +- 0.5 on the phase-mean
// error at each halving, the worst single collision within 0.3 dt / t_c, momentum to round-off.
TEST(DemAnalytic, RestitutionIsSecondOrderInDtAveragedOverContactPhase) {
  const std::vector<double> steps{25.0, 50.0, 100.0, 200.0};  // dt = t_c / n, t_c = sqrt(m_eff / k)
  for (bool floor : {false, true}) {
    for (double zeta : {0.1, 0.4, 0.9, 2.0}) {
      const RestitutionErrors r = restitution_errors(zeta, floor, steps);
      for (std::size_t i = 0; i < steps.size(); ++i) {
        std::printf("[restitution] %s zeta %.1f dt = tc/%3.0f: phase-mean error %.3e, worst %.3e (= %.3f dt/tc)%s\n",
                    floor ? "floor" : "pair ", zeta, steps[i], r.mean[i], r.worst[i], r.worst[i] * steps[i],
                    i ? ("  order " + fmt(std::log2(r.mean[i - 1] / r.mean[i]), 3)).c_str() : "");
        EXPECT_LT(r.worst[i], 0.3 / steps[i]) << zeta;
      }
      for (std::size_t i = 1; i < steps.size(); ++i) {
        const double order = std::log2(r.mean[i - 1] / r.mean[i]);
        EXPECT_GT(order, 1.5) << (floor ? "floor" : "pair") << " zeta " << zeta << " dt = tc/" << steps[i];
        EXPECT_LT(order, 2.5) << (floor ? "floor" : "pair") << " zeta " << zeta << " dt = tc/" << steps[i];
      }
      EXPECT_LT(r.momentum, 1e-12);
    }
  }
}

namespace {

// A rotation-locked grain resting on a floor that shakes as A sin(omega t), Gamma = A omega^2 / g.
// Returns the amplitude of its slip relative to the floor over the last two periods, / A.
double floor_slip(double gamma) {
  const double m = grain_mass();
  const double tc = std::sqrt(m / paper_law.k);
  EngineConfig c = bare(paper_law, tc / 20.0);
  c.box.floor = true;
  c.box.floor_moves = true;
  const double omega = 2.0 * pi * 20.0;  // 20 Hz
  const double A = gamma * c.gravity / (omega * omega);
  c.shaking = {A, omega, 0.0, true};
  Particles p;
  const double x0 = 0.01;
  p.add(x0, r0 - m * c.gravity / paper_law.k, r0, rho0, l0);  // at rest on the floor
  p.inv_i[0] = 0.0;                                           // rotation locked
  p.vx[0] = A * omega;                                        // moving with the floor, whose velocity starts at A omega
  Engine e(c, p);
  const long per_period = std::lround(2.0 * pi / omega / c.dt);
  EXPECT_FALSE(e.advance(3 * per_period));
  double lo = INFINITY, hi = -INFINITY;
  for (long s = 0; s < 2 * per_period; s += 50) {
    EXPECT_FALSE(e.advance(50));
    const double slip = e.particles().x[0] - x0 - e.wall_offset();
    lo = std::min(lo, slip);
    hi = std::max(hi, slip);
  }
  return 0.5 * (hi - lo) / A;
}

}  // namespace

// c. The threshold mechanism: below Gamma = mu friction holds the grain to the floor, above
// it cannot. Sticking, the grain lags the floor only by the tangential spring's stretch,
// m A omega^2 / k = 2e-6 A, plus what the dashpot and the start leave (4e-5 A measured);
// sliding at Gamma = 2 mu, its acceleration is capped at mu g, half the floor's, and it slips
// by a good fraction of A (0.6 A measured).
TEST(DemAnalytic, ShakenFloorSticksBelowMuAndSlidesAbove) {
  const double stick = floor_slip(0.5 * paper_law.mu), slide = floor_slip(2.0 * paper_law.mu);
  std::printf("[shake] slip / A: Gamma = mu/2 %.3e, Gamma = 2 mu %.3e\n", stick, slide);
  EXPECT_LT(stick, 0.01);
  EXPECT_GT(slide, 0.2);
}

namespace {

// A disc of density rho < 1000 in water, no walls: the time-average of its centre height
// over many buoyancy periods, minus the Archimedes equilibrium, / the initial displacement.
double flotation_offset(double rho) {
  const double r = r0, m = grain_mass(r, rho);
  const auto disc = physics::Shape::disc(r);
  const double h_eq = physics::depth_for_immersed_volume(disc, physics::volume(disc) * rho / 1000.0);
  const double level = 0.05, y_eq = level - h_eq + r;
  // Small oscillations: stiffness rho_w g l S(h_eq).
  const double stiffness = 1000.0 * 9.81 * l0 * physics::waterline_area(disc, h_eq);
  const double period = 2.0 * pi * std::sqrt(m / stiffness);  // 0.08 s at rho = 500
  EngineConfig c = bare(paper_law, period / 2000.0);          // no contacts: the buoyancy sets dt
  c.water_level = level;
  const double shift = 0.01 * r;
  Particles p;
  p.add(0.01, y_eq + shift, r, rho, l0);
  Engine e(c, p);
  const long periods = 50, steps = std::lround(periods * period / c.dt);
  double sum = 0.0;
  for (long s = 0; s < steps; ++s) {
    EXPECT_FALSE(e.advance(1));
    sum += e.particles().y[0];
  }
  return (sum / static_cast<double>(steps) - y_eq) / shift;
}

}  // namespace

// d. A grain lighter than water floats at its Archimedes depth: started 1 % of r above it, it
// oscillates about it without damping (no contacts), and its mean height is the equilibrium.
TEST(DemAnalytic, LightGrainFloatsAtArchimedesDepth) {
  for (double rho : {500.0, 300.0}) {
    const double off = flotation_offset(rho);
    std::printf("[float] rho %.0f: (mean height - equilibrium) / displacement = %.3e\n", rho, off);
    // Averaging over 50 periods leaves at most 1 / (pi 50) = 0.6 % of the amplitude (and the
    // window is a whole number of small-oscillation periods); the buoyancy's curvature shifts
    // the mean by S'(h) a^2 / (4 S(h)), 0 at rho = 500 (symmetric) and 0.1 % of a at 300.
    EXPECT_LT(std::abs(off), 0.01);
  }
}

namespace {

struct EnergyError {
  double max_drift = 0.0;  // max_n |E_n - E_0| / E_0
  double per_step = 0.0;   // sum_n |E_{n+1} - E_n| / E_0
};

// Four grains bouncing in a 2 cm box under gravity, no damping, no friction, for 30 ms. E_n is
// the potential energy at step n (Engine::potential_energy) plus the kinetic energy of the
// velocity at step n, the average of the half-step velocities before and after the step.
EnergyError energy_error(double dt) {
  EngineConfig c = bare({20000.0, 0.0, 0.0}, dt);
  c.box.lateral_walls = true;
  c.box.floor = true;
  c.box.width = 0.02;
  Particles p;
  p.add(0.004, 0.006, 0.0020, rho0, l0);
  p.add(0.0085, 0.009, 0.0018, rho0, l0);
  p.add(0.013, 0.012, 0.0022, rho0, l0);
  p.add(0.0165, 0.007, 0.0020, rho0, l0);
  const double v0[4][2] = {{0.10, 0.0}, {-0.10, 0.05}, {0.05, -0.1}, {-0.2, 0.0}};
  for (std::size_t i = 0; i < 4; ++i) p.vx[i] = v0[i][0], p.vy[i] = v0[i][1];
  Engine e(c, p);
  const auto& q = e.particles();
  const long steps = std::lround(0.03 / dt);
  double e0 = 0.0, last = 0.0;
  EnergyError out;
  std::vector<double> vx(4), vy(4), w(4);
  for (long s = 0; s < steps; ++s) {
    const double pe = e.potential_energy();
    vx = q.vx, vy = q.vy, w = q.w;
    EXPECT_FALSE(e.advance(1));
    double ke = 0.0;
    for (std::size_t i = 0; i < 4; ++i) {
      const double ux = 0.5 * (vx[i] + q.vx[i]), uy = 0.5 * (vy[i] + q.vy[i]), uw = 0.5 * (w[i] + q.w[i]);
      ke += 0.5 * q.m[i] * (ux * ux + uy * uy) + 0.5 * uw * uw / q.inv_i[i];
    }
    const double en = pe + ke;
    if (s == 0)
      e0 = en;
    else
      out.per_step += std::abs(en - last);
    out.max_drift = std::max(out.max_drift, std::abs(en - e0));
    last = en;
  }
  out.max_drift /= e0;
  out.per_step /= e0;
  return out;
}

}  // namespace

// e. Without damping or friction the leap-frog conserves energy to second order. In free
// flight it is exact (constant gravity); the error comes from the contacts, and there the
// force has a kink where a contact opens or closes. Each crossing of a kink leaves an energy
// change of c (dt / t_c)^2 E with c depending on where in its step the kink falls: scanning
// dt for one elastic bounce on the floor gives c between -0.14 and +0.14, changing sign from
// one dt to the next. So |E_n - E_0| at a given time is second order only as an envelope, and
// its ratio under halving dt scatters (3.45 then 2.97 here); the sum of the per-step energy
// errors |E_{n+1} - E_n| adds the crossings without their cancellations and is the clean
// measure of the order: it must shrink about 4x per halving. The drift is checked against
// the envelope, |E_n - E_0| < 0.2 (dt / t_c)^2 E_0.
TEST(DemAnalytic, EnergyErrorIsSecondOrderInDt) {
  const double tc = std::sqrt(grain_mass() / 20000.0);
  std::vector<EnergyError> errs;
  for (double f : {20.0, 40.0, 80.0, 160.0}) {
    errs.push_back(energy_error(tc / f));
    std::printf("[energy] dt = tc/%.0f: max |E - E0| / E0 = %.3e (= %.3f (dt/tc)^2), sum |dE| / E0 = %.3e\n", f,
                errs.back().max_drift, errs.back().max_drift * f * f, errs.back().per_step);
    EXPECT_LT(errs.back().max_drift, 0.2 / (f * f));
  }
  for (std::size_t k = 1; k < errs.size(); ++k) {
    const double ratio = errs[k - 1].per_step / errs[k].per_step;
    std::printf("[energy] per-step error ratio for dt halved: %.2f (drift ratio %.2f)\n", ratio,
                errs[k - 1].max_drift / errs[k].max_drift);
    EXPECT_GT(ratio, 3.0);
    EXPECT_LT(ratio, 5.0);
  }
}

// f. A time step above the stability limit: the scene says so with the limit, and an engine
// run with one far too large stops with an Instability naming step, time and particle.
TEST(DemStability, SceneReportsTimeStepAboveTheLimit) {
  DemScene s;
  s.time_step = 1e-6;  // the paper's, just inside the limit
  for (const auto& p : s.problems()) EXPECT_NE(p.key, "time_step") << p.str();
  s.time_step = 1.5 * s.stability();
  const auto problems = s.problems();
  const auto it = std::find_if(problems.begin(), problems.end(),
                               [](const liquefy::ConfigProblem& p) { return p.key == "time_step"; });
  ASSERT_NE(it, problems.end());
  EXPECT_NE(it->message.find("stability limit"), std::string::npos) << it->str();
  EXPECT_NE(it->message.find(fmt(s.stability(), 3)), std::string::npos) << it->str();
}

namespace {

// Checks an instability: where and when, and that the state left behind is finite.
void expect_named_instability(const Engine& e, const std::optional<Instability>& f) {
  ASSERT_TRUE(f.has_value());
  std::printf("[instability] %s\n", f->str().c_str());
  EXPECT_GT(f->step, 0);
  EXPECT_EQ(f->step, e.step_count());
  EXPECT_DOUBLE_EQ(f->t, f->step * e.config().dt);
  EXPECT_GE(f->particle, 0);
  EXPECT_LT(f->particle, static_cast<long>(e.particles().size()));
  const std::string text = f->str();
  EXPECT_NE(text.find("step " + std::to_string(f->step)), std::string::npos) << text;
  EXPECT_NE(text.find("particle " + std::to_string(f->particle)), std::string::npos) << text;
  EXPECT_TRUE(f->what.find("overlap") != std::string::npos || f->what.find("displacement") != std::string::npos ||
              f->what.find("non-finite") != std::string::npos)
      << f->what;
  if (const auto of = f->what.find(" of "); of != std::string::npos) {
    // "overlap with X of R r exceeds L r": the ratio it names is the one that tripped the
    // check, beyond the limit it names (measured before the positions moved on).
    const double reported = std::stod(f->what.substr(of + 4));
    const double limit = std::stod(f->what.substr(f->what.find("exceeds ") + 8));
    EXPECT_GE(reported, limit) << f->what;
  }
  for (std::size_t i = 0; i < e.particles().size(); ++i) {
    EXPECT_TRUE(std::isfinite(e.particles().x[i])) << i;
    EXPECT_TRUE(std::isfinite(e.particles().y[i])) << i;
  }
}

}  // namespace

TEST(DemStability, TooLargeTimeStepStopsAPileWithAnInstability) {
  // A column of three grains resting on the floor of a box, dt = 20 x the limit: within five
  // steps two grains overlap by more than a radius.
  const double limit = stability_limit(paper_law, grain_mass());
  EngineConfig c = bare(paper_law, 20.0 * limit);
  c.box.floor = true;
  c.box.lateral_walls = true;
  c.box.width = 0.02;
  Particles p;
  for (int i = 0; i < 3; ++i) p.add(0.01, r0 + 2.0 * r0 * i, r0, rho0, l0);
  Engine e(c, p);
  expect_named_instability(e, e.advance(100000));
}

TEST(DemStability, TooLargeTimeStepStopsAGrainOnTheFloor) {
  // One grain resting on the floor, dt = 20 x the limit: the floor contact's spring-dashpot
  // diverges like a grain-grain one (walls interact like grains).
  // With the normal force clipped, the diverging contact throws the grain up rather than
  // sinking it into the floor: it flies for seconds, and its landing overlaps too deep.
  const double limit = stability_limit(paper_law, grain_mass());
  EngineConfig c = bare(paper_law, 20.0 * limit);
  c.box.floor = true;
  Particles p;
  p.add(0.01, r0 - grain_mass() * c.gravity / paper_law.k, r0, rho0, l0);
  Engine e(c, p);
  const auto f = e.advance(10000000);
  std::printf("[instability, floor] after %ld steps: y = %.3e m, vy = %.3e m/s\n", e.step_count(), e.particles().y[0],
              e.particles().vy[0]);
  expect_named_instability(e, f);
}

namespace {

// Kinetic energy after `steps` over that at the start of a small linear oscillation of a
// preloaded set-up (contacts never open), or +inf if the engine stopped it as unstable.
double energy_growth(const EngineConfig& c, const Particles& p, long steps) {
  Engine e(c, p);
  const double e0 = e.kinetic_energy();
  if (e.advance(steps)) return INFINITY;
  return e.kinetic_energy() / e0;
}

// n grains of radius r0 in a row along x between the lateral walls, each contact preloaded
// by 1e-4 r0 of overlap, gravity off, with alternating velocities +-1 mm/s: the top mode of
// a chain (amplitude 1e-3 / sqrt(4 k / m) ~ 4 nm, well inside the preload: a linear system).
std::pair<EngineConfig, Particles> squeezed_row(int n, double dt) {
  EngineConfig c = bare(paper_law, dt);
  c.gravity = 0.0;
  c.box.lateral_walls = true;
  const double pitch = 2.0 * r0 * (1.0 - 1e-4);
  c.box.width = pitch * n;
  Particles p;
  for (int i = 0; i < n; ++i) {
    p.add(0.5 * pitch + pitch * i, 0.01, r0, rho0, l0);
    p.vx[static_cast<std::size_t>(i)] = (i % 2 ? -1e-3 : 1e-3);
  }
  return {c, p};
}

}  // namespace

// g. The limit is the derived one (engine.cpp: (k / m_eff) dt^2 + (nu / m_eff) dt < 2 for a
// grain squeezed between two contacts), for a grain between two walls (grain-wall, m_eff = m)
// and for a row of grains (grain-grain, m_eff = m / 2), at the paper's k and nu (zeta 0.65
// and 0.92, where the dashpot sets most of the bound): 3 % below it the oscillation dies, 3 %
// above (6 % for the row, whose 20 grains put its top mode a little under the infinite
// chain's) it grows until the engine stops it. The old dashpot on v_{n-1/2} binds at
// w + 4 g < 2: 0.61 of this bound for the wall case.
TEST(DemStability, DerivedLimitHoldsForAGrainBetweenWallsAndARowOfGrains) {
  const double m = grain_mass();
  struct Case {
    const char* what;
    int n;
    double m_eff, above;
  };
  for (const Case& k : {Case{"grain between walls", 1, m, 1.03}, Case{"row of 20 grains", 20, 0.5 * m, 1.06}}) {
    const double limit = contact_stability_limit(paper_law, k.m_eff);
    const auto [c_lo, p_lo] = squeezed_row(k.n, 0.97 * limit);
    const auto [c_hi, p_hi] = squeezed_row(k.n, k.above * limit);
    const double below = energy_growth(c_lo, p_lo, 100000), beyond = energy_growth(c_hi, p_hi, 100000);
    std::printf("[stability] %s: limit %.4e s; energy after 1e5 steps / start: %.2e at 0.97 x, %.2e at %.2f x\n",
                k.what, limit, below, beyond, k.above);
    EXPECT_LT(below, 1e-6) << k.what;
    EXPECT_GT(beyond, 10.0) << k.what;  // slow growth so near the bound: |z| - 1 ~ 5e-5 per step
  }
}

namespace {

// Two of the smallest discs (0.76 r0) stacked on the floor under gravity, the upper one
// given a spin of 1 rad/s: the tangential contacts, where rotation makes the lightest
// reduced mass (m / 6 grain-grain), bind the bed's limit. Returns the kinetic energy left
// after 0.3 s (J), or +inf if the engine stopped the run.
double stacked_discs_energy(double dt) {
  EngineConfig c = bare(paper_law, dt);
  c.box.floor = true;
  c.box.lateral_walls = true;  // a column: the upper disc cannot roll off the lower one
  const double r = 0.76 * r0, m = grain_mass(r);
  c.box.width = 2.0 * r * (1.0 + 1e-4);
  Particles p;
  p.add(c.box.width / 2, r - m * c.gravity / paper_law.k, r, rho0, l0);
  p.add(c.box.width / 2, 3.0 * r - 3.0 * m * c.gravity / paper_law.k, r, rho0, l0);
  p.w[1] = 1.0;
  Engine e(c, p);
  if (e.advance(std::lround(0.3 / dt))) return INFINITY;
  return e.kinetic_energy();
}

}  // namespace

// h. Two stacked smallest discs in a column, spun 1 rad/s: under the old dashpot (on
// v_{n-1/2}) they kept chattering at the Coulomb cap at 1.5e-6, 1.6e-6 and 1.65e-6 s, steps
// the old limit (1.69e-6 s) accepted, with 0.5e-15 to 3.8e-15 J left after 0.3 s (8e-33 J at
// 1e-6 s; measured on the old engine, see README "Time step"). With the trapezoidal dashpot
// they come to rest at those steps and at the bed limit. The bed limit is conservative here
// (measured: at rest up to 3 x, chattering from 3.5 x: their contacts are not the squeezed
// chain the bound assumes); at 4 x they chatter, so the test can tell the two apart.
TEST(DemStability, StackedSmallestDiscsComeToRestAtStepsTheOldSchemeChatteredAt) {
  DemScene s;  // the paper's grains
  const double limit = s.stability();
  for (double dt : {1.6e-6, 1.65e-6, limit}) {
    const double left = stacked_discs_energy(dt);
    std::printf("[stability] stacked discs, dt = %.4e s (bed limit %.4e s): energy left after 0.3 s %.2e J\n", dt,
                limit, left);
    EXPECT_LT(left, 1e-20) << dt;
  }
  const double chatter = stacked_discs_energy(4.0 * limit);
  std::printf("[stability] stacked discs at 4 x the bed limit: %.2e J\n", chatter);
  EXPECT_GT(chatter, 1e-16);
}

TEST(DemStability, NonFiniteValueStopsTheRun) {
  EngineConfig c = bare(paper_law, 1e-6);
  c.box.floor = true;
  Particles p;
  p.add(0.01, r0, r0, rho0, l0);
  p.add(0.02, r0, r0, rho0, l0);
  Engine e(c, p);
  ASSERT_FALSE(e.advance(10));
  e.mutable_particles().vx[1] = NAN;
  const auto f = e.advance(10);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->what, "non-finite position");
  EXPECT_EQ(f->particle, 1);
  EXPECT_EQ(f->step, 11);
}

namespace {

// 40 grains of 1.6-2.4 mm on a jittered lattice in a 3 cm box, nearly touching, falling onto
// the floor: many contacts, and the neighbour list rebuilt every few hundred steps.
Particles falling_grains() {
  Particles p;
  for (int k = 0; k < 40; ++k) {
    const int col = k % 6, row = k / 6;
    const double r = r0 * (0.8 + 0.4 * ((k * 37) % 11) / 10.0);
    p.add(0.0027 + 0.0048 * col + 1e-4 * ((k * 13) % 5), 0.0025 + 0.0046 * row, r, rho0, l0);
    p.vx.back() = 0.05 * (((k * 7) % 9) / 4.0 - 1.0);
  }
  return p;
}

EngineConfig falling_config(int threads) {
  EngineConfig c = bare(paper_law, 1e-6);
  c.box.floor = true;
  c.box.lateral_walls = true;
  c.box.width = 0.03;
  c.threads = threads;
  return c;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(),
                                            [](double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; });
}

void expect_same_state(const Engine& a, const Engine& b, const std::string& what) {
  EXPECT_EQ(a.step_count(), b.step_count()) << what;
  EXPECT_EQ(a.time(), b.time()) << what;
  EXPECT_TRUE(same_bits(a.particles().x, b.particles().x)) << what << ": x";
  EXPECT_TRUE(same_bits(a.particles().y, b.particles().y)) << what << ": y";
  EXPECT_TRUE(same_bits(a.particles().vx, b.particles().vx)) << what << ": vx";
  EXPECT_TRUE(same_bits(a.particles().vy, b.particles().vy)) << what << ": vy";
  EXPECT_TRUE(same_bits(a.particles().w, b.particles().w)) << what << ": w";
}

Particles placeholder() {  // any particles: load replaces them (DemRun::restore uses one such)
  Particles p;
  p.add(0.0, 1.0, 0.001, 2000.0, l0);
  return p;
}

// Runs 10000 steps, saves, runs 20000 more; loads the state into new engines built from the
// same grains and from a placeholder grain, runs 20000 steps in each, and compares.
void checkpoint_continues_bitwise(int threads) {
  const long before = 10000, after = 20000;
  Engine a(falling_config(threads), falling_grains());
  ASSERT_FALSE(a.advance(before));
  std::stringstream state;
  a.save(state);
  const std::string saved = state.str();
  const long rebuilds = a.rebuilds();
  ASSERT_FALSE(a.advance(after));
  EXPECT_GT(a.rebuilds(), rebuilds + 5);  // the continuation rebuilds the list: the test covers it

  for (const bool same : {true, false}) {
    const std::string what = std::to_string(threads) + " thread(s), loaded into an engine built from " +
                             (same ? "the same grains" : "a placeholder grain");
    Engine b(falling_config(threads), same ? falling_grains() : placeholder());
    std::istringstream in(saved);
    b.load(in);
    EXPECT_EQ(b.step_count(), before);
    ASSERT_FALSE(b.advance(after));
    std::printf("[checkpoint] %s: rebuilds after the save %ld (original) %ld (restored)\n", what.c_str(),
                a.rebuilds() - rebuilds, b.rebuilds() - rebuilds);
    expect_same_state(a, b, what);
  }
}

}  // namespace

// g. A checkpoint continues bit for bit, with one thread and with two, whatever particles the
// engine that loads it was built with: the saved state must fix everything the stepping
// depends on (with two threads that includes the neighbour list's length, which decides how
// the pairs are split between the threads and so the order of the force sums).
TEST(DemRestart, CheckpointContinuesBitwiseOneThread) { checkpoint_continues_bitwise(1); }
TEST(DemRestart, CheckpointContinuesBitwiseTwoThreads) { checkpoint_continues_bitwise(2); }

TEST(DemRestart, SameSceneSameThreadsSameOutput) {
  for (int threads : {1, 2}) {
    Engine a(falling_config(threads), falling_grains()), b(falling_config(threads), falling_grains());
    ASSERT_FALSE(a.advance(20000));
    ASSERT_FALSE(b.advance(20000));
    expect_same_state(a, b, std::to_string(threads) + " thread(s)");
  }
}

// Two threads split the particles and the pairs; the forces of the pairs across the split
// are added from the other thread's buffer. Both must give the one-thread motion up to the
// order of the sums: a lost or doubled boundary force, or a race, shows as a difference of
// the size of the contact forces themselves (many orders above 1e-9 of a radius).
TEST(DemThreads, TwoThreadsFollowOneThread) {
  Engine settle(falling_config(1), falling_grains());
  ASSERT_FALSE(settle.advance(200000));  // 0.2 s: a heap in contact across the threads' split
  Engine one(falling_config(1), settle.particles()), two(falling_config(2), settle.particles());
  for (int chunk = 0; chunk < 10; ++chunk) {
    ASSERT_FALSE(one.advance(100));
    ASSERT_FALSE(two.advance(100));
    const auto &a = one.particles(), &b = two.particles();
    for (std::size_t i = 0; i < a.size(); ++i) {
      ASSERT_NEAR(a.x[i], b.x[i], 1e-9 * r0) << "particle " << i << " after " << one.step_count() << " steps";
      ASSERT_NEAR(a.y[i], b.y[i], 1e-9 * r0) << "particle " << i << " after " << one.step_count() << " steps";
      ASSERT_NEAR(a.w[i], b.w[i], 1e-6 * (std::abs(a.w[i]) + 1.0)) << "particle " << i;
    }
  }
  // The grains really press on each other: a heap of 40 discs has about 2 contacts each.
  const auto counts = two.contact_counts();
  std::printf("[threads] %d contacts (both ends) among %zu grains\n", std::accumulate(counts.begin(), counts.end(), 0),
              counts.size());
  EXPECT_GT(std::accumulate(counts.begin(), counts.end(), 0), 60);
}

// Contact counts (for output) include wall contacts: a grain at rest on the floor touches
// it whether or not its tangential spring has been stretched.
TEST(DemOutput, ContactCountsIncludeWallContacts) {
  const double m = grain_mass();
  EngineConfig c = bare(paper_law, 1e-6);
  c.box.floor = true;
  Particles p;
  p.add(0.01, r0 - 2.0 * m * c.gravity / paper_law.k, r0, rho0, l0);        // on the floor, carrying both
  p.add(0.01, 3.0 * r0 - 3.0 * m * c.gravity / paper_law.k, r0, rho0, l0);  // on the first
  Engine e(c, p);
  ASSERT_FALSE(e.advance(20000));
  ASSERT_GT(r0 - e.particles().y[0], 0.0);  // pressed into the floor
  const auto counts = e.contact_counts();
  EXPECT_EQ(counts[0], 2);  // the floor and the grain above
  EXPECT_EQ(counts[1], 1);
  EXPECT_EQ(e.touching_pair_count(), 1);  // grain on grain; the floor is no listed pair
}

// h. A small bed packed by the paper's protocol.
TEST(DemPacking, SmallBedPorosity) {
  DemScene s;
  s.count = 200;
  s.box_width = 0.05;
  s.time_step = 1e-6;
  ASSERT_TRUE(s.problems().empty());
  const auto t0 = std::chrono::steady_clock::now();
  const Bed bed = pack_bed(s, 1);
  const double wall = seconds_since(t0);
  std::printf(
      "[packing] %zu grains, porosity %.4f, water level %.4f m, simulated %.3f s, %.3e particle-steps, wall %.2f s\n",
      bed.grains.size(), bed.porosity, bed.water_level, bed.packing_time, static_cast<double>(bed.particle_steps),
      wall);
  for (const auto& n : bed.notes) std::printf("[packing] note: %s\n", n.c_str());
  EXPECT_EQ(bed.grains.size(), 200u);
  EXPECT_GT(bed.water_level, 0.0);
  EXPECT_GE(bed.porosity, 0.18);
  EXPECT_LE(bed.porosity, 0.24);
}

TEST(DemHistory, TangentialSpringSurvivesRebuildsAndResetsWhenTheContactOpens) {
  // Grain 0 held fixed; grain 1 pressed onto it from above and dragged sideways slowly, so
  // the contact sticks and its tangential spring stretches.
  EngineConfig c;
  c.law = {20000.0, 0.0, 0.6};
  c.dt = 1e-7;
  c.gravity = 0.0;
  c.thickness = 2e-4;
  c.box.floor = false;
  c.box.lateral_walls = false;
  Particles p;
  const double r = 0.002;
  p.add(0.0, 0.0, r, 1050.0, c.thickness);
  p.add(0.0, 2.0 * r - 1e-5, r, 1050.0, c.thickness);  // 10 um overlap
  p.inv_m[0] = 0.0;
  p.inv_i[0] = 0.0;
  p.inv_i[1] = 0.0;  // no rolling: the contact point moves with the grain
  p.vx[1] = 1e-4;    // m/s, far below the sliding threshold over these few steps
  Engine e(c, p);
  ASSERT_FALSE(e.advance(100));
  const auto before = e.tangential_spring(0, 1);
  ASSERT_TRUE(before);
  // It stretched by about vt dt a step (t = (-1, 0), so vt = vx of grain 1), a little less
  // as the spring slows the grain down.
  EXPECT_GT(*before, 0.5 * 100 * 1e-4 * 1e-7);
  EXPECT_LT(*before, 100 * 1e-4 * 1e-7);
  // A neighbour-list rebuild (forced by editing the particles) keeps the spring: one more
  // step adds vt dt to it (a lost history would leave only that increment, 1 % of it).
  const double increment = e.particles().vx[1] * c.dt;
  e.mutable_particles();
  ASSERT_FALSE(e.advance(1));
  ASSERT_TRUE(e.tangential_spring(0, 1));
  EXPECT_NEAR(*e.tangential_spring(0, 1), *before + increment, 0.05 * std::abs(increment));
  // Opening the contact (still within the list's skin) resets it.
  e.mutable_particles().y[1] = 2.0 * r + 1e-5;
  ASSERT_FALSE(e.advance(1));
  ASSERT_TRUE(e.tangential_spring(0, 1));
  EXPECT_EQ(*e.tangential_spring(0, 1), 0.0);
}
