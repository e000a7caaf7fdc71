// The DEM under a recorded motion (issue 12, "The DEM under a record"): the walls follow the
// record's baseline-corrected displacement, evaluated exactly at every engine step from the
// piecewise-linear acceleration (engine.hpp WallRecord). Checked by hand on a three-sample
// record, against the analytic sine it was sampled from (an error second order in the
// record's dt, as the interpolation predicts), on a grain carried by the floor against the
// sine drive, and through a DemRun's checkpoint.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <vector>

#include "liquefy/core/units.hpp"
#include "liquefy/dem/bed.hpp"
#include "liquefy/dem/engine.hpp"
#include "liquefy/dem/run.hpp"
#include "liquefy/motion/baseline.hpp"
#include "liquefy/motion/ground_motion.hpp"

using namespace liquefy;
using namespace liquefy::dem;

namespace {

// The walls' record of x = A sin(2 pi f t) sampled every dt over `periods` whole periods:
// baseline-corrected as `liquefy dem --motion` does (io/dem_shaking.cpp wall_record), which
// for whole periods restores v = A w cos(w t) and d = A sin(w t) (motion/baseline.hpp).
std::shared_ptr<const WallRecord> sine_record(double amplitude, double f, double periods, double dt) {
  const motion::GroundMotion m = motion::sine_motion(amplitude, f, periods / f, dt);
  const motion::CorrectedMotion c = motion::baseline_correct(m);
  auto r = std::make_shared<WallRecord>();
  r->dt = dt;
  r->a = c.motion.a;
  r->v = c.v;
  r->d = c.d;
  r->fnv1a64 = static_cast<std::uint64_t>(1e6 * dt);  // any value that tells these records apart
  return r;
}

constexpr double r0 = 0.002, rho0 = 1050.0, l0 = 2e-4;
constexpr ContactLaw paper_law{20000.0, 0.3, 0.6};

// A 2 cm box with walls and a moving floor.
EngineConfig box_config(double dt = 1e-6) {
  EngineConfig c;
  c.law = paper_law;
  c.dt = dt;
  c.thickness = l0;
  c.box.width = 0.02;
  c.box.floor_moves = true;
  c.threads = 1;
  return c;
}

}  // namespace

// By hand: a = 0, 1, 1 m/s^2 at dt = 0.1 s from rest. Integrals (baseline.hpp's formulas):
// v = 0, 0.05, 0.15 m/s; d = 0, 0.1^2 / 6 = 1.6667e-3, 1.6667e-3 + 0.1 x 0.05 + 0.01 / 2 = 0.0116667 m.
// At tau = 0.05 s (u = 0.05 into the first interval, slope 10 m/s^3): a = 0.5, v = 10 u^2 / 2 =
// 0.0125, d = 10 u^3 / 6 = 2.0833e-4. After the end the walls rest at d_last.
TEST(DemRecord, WallRecordIsTheCubicOfTheLinearAccelerationByHand) {
  WallRecord r;
  r.dt = 0.1;
  r.a = {0.0, 1.0, 1.0};
  r.v = {0.0, 0.05, 0.15};
  r.d = {0.0, 0.1 * 0.1 / 6.0, 0.1 * 0.1 / 6.0 + 0.1 * 0.05 + 0.1 * 0.1 * (1.0 / 3.0 + 1.0 / 6.0)};
  ASSERT_EQ(r.problem(), "");
  EXPECT_NEAR(r.acceleration(0.05), 0.5, 1e-15);
  EXPECT_NEAR(r.velocity(0.05), 0.0125, 1e-15);
  EXPECT_NEAR(r.displacement(0.05), 10.0 * std::pow(0.05, 3) / 6.0, 1e-15);
  // Second interval: constant a = 1 from v = 0.05.
  EXPECT_NEAR(r.velocity(0.15), 0.05 + 0.05, 1e-15);
  EXPECT_NEAR(r.displacement(0.15), r.d[1] + 0.05 * 0.05 + 0.5 * 0.05 * 0.05, 1e-15);
  // The samples themselves, and continuity across them.
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(r.displacement(0.1 * k), r.d[k], 1e-15) << k;
    EXPECT_NEAR(r.velocity(0.1 * k), r.v[k], 1e-15) << k;
  }
  EXPECT_EQ(r.displacement(0.5), r.d.back());
  EXPECT_EQ(r.velocity(0.5), 0.0);
  EXPECT_EQ(r.acceleration(0.5), 0.0);
  EXPECT_EQ(r.displacement(-1.0), 0.0);
  r.v.pop_back();
  EXPECT_NE(r.problem(), "");
}

// The engine's walls under a sine sampled every dt_rec: the linear interpolant of a concave
// stretch of a = -A w^2 sin(w t) lies inside it, by w^2 a dt_rec^2 / 12 on average, so the
// wall's displacement is A sin(w t) to a relative (w dt_rec)^2 / 12 (4.7e-4 at 1 ms and 12 Hz):
// halving dt_rec divides the error by 4. The box's acceleration over one engine step is the
// interpolated record's, exactly: v is quadratic in each interval, so its difference over a
// step is a at the step's middle.
TEST(DemRecord, WallsFollowTheSampledSineToSecondOrderInTheRecordsStep) {
  const double A = 1e-3, f = 12.0, w = 2.0 * pi * f, t0 = 0.37;
  double previous = 0.0;
  for (double dt_rec : {2e-3, 1e-3, 5e-4}) {
    EngineConfig c = box_config();
    c.box.lateral_walls = c.box.floor = false;
    Particles one;
    one.add(0.0, 1.0, r0, rho0, l0);
    Engine e(c, one);
    ASSERT_FALSE(e.advance(370000));  // to t0 = 0.37 s: shaking starts at a time that is not 0
    e.set_shaking({0.0, 0.0, e.time(), true, sine_record(A, f, 3.0, dt_rec)});
    double worst_d = 0.0, worst_v = 0.0, worst_a = 0.0;
    for (int k = 0; k < 250; ++k) {
      ASSERT_FALSE(e.advance(997));  // 997 steps: not commensurate with the record's samples
      const double tau = e.time() - t0;
      worst_d = std::max(worst_d, std::abs(e.wall_offset() - A * std::sin(w * tau)));
      worst_v = std::max(worst_v, std::abs(e.wall_velocity() - A * w * std::cos(w * tau)));
      // One more step: the box's acceleration against the record's at the step's middle.
      const double v1 = e.wall_velocity();
      ASSERT_FALSE(e.advance(1));
      const double a_box = (e.wall_velocity() - v1) / c.dt;
      worst_a =
          std::max(worst_a, std::abs(a_box - e.config().shaking.record->acceleration(e.time() - t0 - 0.5 * c.dt)));
    }
    const double predicted = A * std::pow(w * dt_rec, 2) / 12.0;
    std::printf(
        "[record] dt_rec %.0e s: max |d - A sin| = %.3e m (predicted %.3e), max |v - A w cos| = %.3e m/s, "
        "max |a_box - a_rec| = %.3e m/s^2\n",
        dt_rec, worst_d, predicted, worst_v, worst_a);
    EXPECT_LT(worst_d, 1.5 * predicted);
    EXPECT_GT(worst_d, 0.5 * predicted);  // the error is the interpolation's, not something larger or a lucky zero
    EXPECT_LT(worst_v, 1.5 * predicted * w);
    EXPECT_LT(worst_a, 1e-6 * A * w * w);  // rounding of a difference of velocities over 1e-6 s
    if (previous > 0.0) {
      EXPECT_NEAR(previous / worst_d, 4.0, 0.6) << "second order in dt_rec";
    }
    previous = worst_d;
  }
}

// A grain on the moving floor, shaken at Gamma 0.3 < mu = 0.6 by the sine drive and by the
// sine's record at 10 Hz for 0.1 s (one period): it sticks, so it moves with the floor, and
// its path under the record differs from its path under the sine by about what the floors
// differ by, (w dt_rec)^2 / 12 of A: 2.5e-11 m sampled at 1e-5 s, 9.8e-7 m at 2e-3 s
// (measured 3.5e-11 and 1.4e-6 m: the start, where it slides until it has caught up with the
// floor, adds its share). A heap would not do: its contacts amplify any difference
// chaotically (1e-14 m of wall grew to 4e-5 m in 0.05 s on a 30-grain heap).
TEST(DemRecord, AGrainStickingToTheFloorFollowsTheRecordAsTheSine) {
  const double f = 10.0, w = 2.0 * pi * f, A = 0.3 * standard_gravity / (w * w);  // 10 Hz: whole periods at both steps
  EngineConfig c = box_config();
  c.box.lateral_walls = false;
  Particles one;
  one.add(0.01, r0, r0, rho0, l0);
  one.inv_i[0] = 0.0;  // rotation locked: a free disc rolls on a moving floor instead of going with it
  Engine rest(c, one);
  ASSERT_FALSE(rest.advance(50000));
  auto run = [&](std::shared_ptr<const WallRecord> record) {
    Engine e(c, rest.particles());
    e.set_shaking(record ? WallDrive{0.0, 0.0, 0.0, true, record} : WallDrive{A, w, 0.0, true, nullptr});
    // The floor starts at full speed A w (as the sine does): the grain slides until it has
    // caught up, then sticks. `path`: how far the grain's travel strays from the floor's after
    // the first quarter period.
    double path = 0.0, gap0 = 0.0;
    std::vector<double> x;
    for (int k = 0; k < 100; ++k) {
      EXPECT_FALSE(e.advance(1000));
      x.push_back(e.particles().x[0]);
      const double gap = x.back() - e.wall_offset();
      if (k == 25) gap0 = gap;
      if (k > 25) path = std::max(path, std::abs(gap - gap0));
    }
    return std::pair{x, path};
  };
  const auto [sine, slip] = run(nullptr);
  const auto fine = run(sine_record(A, f, 1.0, 1e-5)).first, coarse = run(sine_record(A, f, 1.0, 2e-3)).first;
  double d_fine = 0.0, d_coarse = 0.0;
  for (std::size_t k = 0; k < sine.size(); ++k)
    d_fine = std::max(d_fine, std::abs(fine[k] - sine[k])),
    d_coarse = std::max(d_coarse, std::abs(coarse[k] - sine[k]));
  const double predicted_coarse = A * std::pow(w * 2e-3, 2) / 12.0, predicted_fine = A * std::pow(w * 1e-5, 2) / 12.0;
  std::printf(
      "[record] grain on the floor: off the floor's path by %.3e m (A = %.3e m); record at 1e-5 s off the sine "
      "run by %.3e m (walls %.3e), at 2e-3 s by %.3e m (walls %.3e)\n",
      slip, A, d_fine, predicted_fine, d_coarse, predicted_coarse);
  // It sticks: it moves with the floor up to the tangential spring's give, m Gamma g / k_t
  // (about 4e-10 m here, measured 2.4e-8 m with the normal spring's rocking): far below A.
  EXPECT_LT(slip, 1e-4 * A);
  EXPECT_LT(d_fine, 2.0 * predicted_fine + 1e-12);
  EXPECT_GT(d_coarse, 0.5 * predicted_coarse);
  EXPECT_LT(d_coarse, 2.0 * predicted_coarse);
}

// A DemRun under a record: its checkpoint continues bit for bit (the record given back on
// restore, engine.hpp), and a checkpoint is refused for another record or for the sine.
TEST(DemRecord, ARecordRunsCheckpointContinuesBitwiseAndKnowsItsRecord) {
  DemScene s;
  s.count = 120;
  s.box_width = 0.05;
  s.time_step = 1e-6;
  ASSERT_TRUE(s.problems().empty());
  const Bed bed = pack_bed(s, 1);
  const double f = 10.0, w = 2.0 * pi * f, A = 0.2 * standard_gravity / (w * w);
  ShakeSpec shake{A, f, 0.04, sine_record(A, f, 1.0, 1e-3)};
  DemRun run(s, bed, shake, 1);
  ASSERT_TRUE(run.rest().rested) << run.rest().str();
  ASSERT_FALSE(run.advance(0.01));
  std::stringstream saved;
  run.save(saved);
  ASSERT_FALSE(run.advance(0.01));
  {
    std::istringstream in(saved.str());
    DemRun back = DemRun::restore(s, shake, 1, in);
    ASSERT_FALSE(back.advance(0.01));
    ASSERT_EQ(back.rows().size(), run.rows().size());
    const DemRow &a = run.rows().back(), &b = back.rows().back();
    EXPECT_EQ(a.x, b.x);
    EXPECT_EQ(a.y, b.y);
    EXPECT_EQ(a.box_x, b.box_x);
    EXPECT_NE(a.box_x, 0.0);
  }
  // The summary's peaks are the record's: Gamma 0.2 and PGV A w to the interpolation's 3.3e-4.
  const DemSummary sum = run.summary();
  EXPECT_NEAR(sum.gamma, 0.2, 1e-3);
  EXPECT_NEAR(sum.pgv, A * w, 2e-3 * A * w);
  ShakeSpec other = shake;
  other.record = sine_record(A, f, 1.0, 5e-4);
  ShakeSpec sine{A, f, 0.04};
  for (const ShakeSpec* wrong : {&other, &sine}) {
    std::istringstream in(saved.str());
    EXPECT_THROW(DemRun::restore(s, *wrong, 1, in), std::runtime_error);
  }
}
