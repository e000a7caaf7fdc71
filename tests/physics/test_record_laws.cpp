// Every record law reduces to the paper's sine model for a sine record: the scene's sine
// sampled finely over whole periods, read as a record (its equivalent sine A = PGV^2 / PGA,
// w = PGA / PGV, and the law's mobility on its grid), gives the sine scene's h(t).
//
// Sampling: a sample on every peak of a and v (T/4 a whole number of dt), so the record's PGA
// is A w^2 exactly and each law's envelope window holds a peak. The record's PGV comes from
// the trapezoid velocity of the sampled sine, within about (w dt)^2 / 12 of A w (1e-6 to
// 2e-5 here); alpha, and so the speed of the sinking, moves by that much, and h(t) by at most
// that fraction of the motion D = |h0 - h_eq|. The integrations run at rtol = 1e-10, each
// within the ladder's ODE share 100 rtol h_scale / D. The tolerance is both, times 3 for the
// record run's restarts at its stretches of constant drag (each restart a fresh integration
// within its own tolerance) and the inertial overshoot; well below any change in the law
// (a 1 % change of alpha moves h by about 1e-3 of D on these runs, far outside it).
#include <gtest/gtest.h>

#include <cmath>

#include "liquefy/core/error.hpp"
#include "liquefy/core/units.hpp"
#include "liquefy/io/scene_reader.hpp"
#include "liquefy/motion/baseline.hpp"
#include "liquefy/motion/ground_motion.hpp"
#include "liquefy/motion/record_law.hpp"
#include "liquefy/physics/mobility.hpp"
#include "liquefy/physics/thresholds.hpp"
#include "liquefy/sinking/error_bounds.hpp"
#include "liquefy/sinking/sink.hpp"

namespace {

using namespace liquefy;

struct Case {
  const char* scene;
  double periods;   // whole periods of shaking
  int per_quarter;  // samples per quarter period
  const char* model;
};

double peak(const std::vector<double>& x) {
  double p = 0.0;
  for (double v : x) p = std::max(p, std::abs(v));
  return p;
}

// split: every other interval's mobility raised by 2e-9 (just past the merging tolerance),
// so the record run restarts the integration at every sample, carrying (h, v) across.
void check_reduces(const Case& c, std::string_view law, bool split = false) {
  SCOPED_TRACE(std::string(c.scene) + ", " + std::string(law) + ", model " + c.model);
  auto loaded = io::load_scene(std::string(LIQUEFY_SOURCE_DIR) + "/models/" + c.scene);
  physics::Scene sine = loaded.scene;
  const double f = sine.shaking->frequency, T = 1.0 / f;
  const double dt = T / (4.0 * c.per_quarter), duration = c.periods * T;
  sine.shaking->duration = duration;
  sinking::SinkOptions o = loaded.solver;
  o.model = c.model;
  o.integrator = "auto";
  o.integrator_options.rtol = 1e-10;
  o.tolerance = 1e-6;
  o.output_points = static_cast<int>(c.periods) * 4 + 1;  // every quarter period: on the record's grid

  const motion::GroundMotion rec = motion::sine_motion(*sine.shaking, duration, dt);
  const auto corrected = motion::baseline_correct(rec);
  const double pga = peak(rec.a), pgv = peak(corrected.v);
  physics::Scene driven = sine;
  driven.shaking = physics::implied_sine(pga, pgv);
  driven.shaking->duration = rec.duration();
  const auto th =
      physics::compute_thresholds(sine.medium, sine.intruder.shape, sine.intruder.density, sine.intruder.initial_depth);
  physics::Mobility mob = motion::record_mobility(law, rec, {th.gamma_hl, sine.drag});
  for (double m : mob.factor) ASSERT_NEAR(m, 1.0, 1e-6) << "a sine's mobility is 1";
  if (split)
    for (std::size_t k = 1; k < mob.factor.size(); k += 2) mob.factor[k] *= 1.0 + 2e-9;

  const auto a = sinking::run_sink(sine, o);
  const auto b = sinking::run_sink(driven, o, mob);
  ASSERT_TRUE(a.integrated && b.integrated);
  ASSERT_EQ(a.choice.model, b.choice.model);
  const double D = std::abs(*a.h_eq - a.h0);
  const double pgv_error = std::abs(pgv / sine.shaking->pgv() - 1.0);
  const double h_scale = std::max({a.height, a.h0, *a.h_eq});
  const double tol = 3.0 * (pgv_error + sinking::ode_error_per_rtol * 1e-10 * h_scale / D) * D;
  double worst = 0.0;
  for (std::size_t i = 0; i < a.result.t.size(); ++i) {
    const auto k = static_cast<std::size_t>(std::llround(a.result.t[i] / dt));
    ASSERT_LT(k, b.result.t.size());
    ASSERT_NEAR(b.result.t[k], a.result.t[i], 1e-9 * duration);
    worst = std::max(worst, std::abs(b.result.h[k] - a.result.h[i]));
  }
  EXPECT_LE(worst, tol) << "max |h_record - h_sine| = " << worst << " m, D = " << D << " m, PGV error " << pgv_error;
  EXPECT_NEAR(b.h_final, a.h_final, tol);
  ASSERT_TRUE(b.record);
  EXPECT_EQ(b.record->law, law);
  EXPECT_NEAR(b.record->fluid_time, duration, 1e-9 * duration);
  if (split) {
    EXPECT_GE(b.record->segments, static_cast<long>(mob.factor.size() / 2));
  }
}

TEST(RecordLaws, EachReducesToTheSineModelForASineRecord) {
  // The lab sphere (inertial, underdamped), the DEM disc (overdamped) and the footing (box,
  // closed form per stretch).
  const Case cases[] = {
      {"lab_experiment.toml", 4, 400, "inertial"}, {"lab_experiment.toml", 4, 400, "overdamped"},
      {"paper_dem.toml", 24, 100, "overdamped"},   {"footing_on_sand.toml", 12, 250, "overdamped"},
      {"footing_on_sand.toml", 12, 250, "auto"},
  };
  for (const auto& law : motion::record_laws())
    for (const auto& c : cases) check_reduces(c, law.name);
}

TEST(RecordLaws, RestartingAtEverySampleKeepsTheSineCurve) {
  // The stretches' hand-over: the inertial sphere carries its velocity across each restart;
  // the overdamped disc and the box's closed form restart from h alone.
  const Case cases[] = {
      {"lab_experiment.toml", 2, 100, "inertial"},
      {"paper_dem.toml", 12, 25, "overdamped"},
      {"footing_on_sand.toml", 4, 50, "auto"},
  };
  for (const auto& c : cases) check_reduces(c, motion::default_record_law, true);
}

TEST(RecordLaws, AreRegisteredByNameAndAnUnknownOneIsRefused) {
  EXPECT_GE(motion::record_laws().size(), 2u);
  EXPECT_NE(motion::find_record_law(motion::default_record_law), nullptr);
  const auto m = motion::sine_motion(0.001, 2.0, 2.0, 0.01);
  try {
    motion::record_mobility("pgv-envelop", m, {});
    FAIL() << "an unknown law must be refused";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("pgv-envelope | threshold-gated"), std::string::npos) << e.what();
  }
}

TEST(RecordLaws, GatedLawIsRigidWhereTheEnvelopeIsBelowGammaHlAndTheEnvelopeLawFollowsThePgv) {
  // A sine at 0.2 g for 2 s, then 0.01 g for 2 s (2 Hz, dt = 1e-3): below Gamma_HL = 0.05 the
  // gated law holds the medium rigid once the envelope window (one period, centred) has left
  // the strong part, i.e. fluid for 2 s + half a period. The envelope law's mobility is the
  // running max of |v| over the window over the PGV: checked against a brute-force maximum
  // over each window, and small (the PGV ratio, 0.05, plus what the one-line baseline
  // correction leaves of the two parts' different velocity offsets) in the weak part.
  const double f = 2.0, w = 2.0 * pi * f, dt = 1e-3;
  motion::GroundMotion m;
  m.dt = dt;
  for (int i = 0; i <= 4000; ++i) {
    const double t = i * dt, g = t <= 2.0 ? 0.2 : 0.01;
    m.a.push_back(g * standard_gravity * std::sin(w * t));
  }
  const physics::DragLaw drag;
  const auto gated = motion::record_mobility("threshold-gated", m, {0.05, drag});
  const auto env = motion::record_mobility("pgv-envelope", m, {0.05, drag});
  EXPECT_EQ(gated.factor[500], 1.0);
  EXPECT_EQ(gated.factor[3500], 0.0);
  EXPECT_NEAR(gated.fluid_time(), 2.0 + 0.25, 0.02);

  const auto v = motion::baseline_correct(m).v;
  const std::size_t win = motion::envelope_window(m);
  EXPECT_NEAR(static_cast<double>(win) * dt, 1.0 / f, 0.05 / f) << "one dominant period";
  const double pgv = peak(v);
  for (std::size_t k = 0; k + 1 < m.size(); k += 37) {
    const std::size_t s = std::min(k > win / 2 ? k - win / 2 : 0, m.size() - 1 - win);
    double e = 0.0;
    for (std::size_t j = s; j <= s + win; ++j) e = std::max(e, std::abs(v[j]));
    ASSERT_NEAR(env.factor[k], e / pgv, 1e-12) << "k = " << k;
  }
  EXPECT_LT(env.factor[3500], 0.2 * env.factor[500]);
}

}  // namespace
