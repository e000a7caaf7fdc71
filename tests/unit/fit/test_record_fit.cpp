// The fit under a record law (issue 12: "fit, which then takes record-driven runs"). For the
// overdamped and linear models the law's mobility m(t) only rescales time, so the fit models a
// record-driven run as its equivalent sine at the warped time tau(t) = integral of m dt
// (physics::mobile_times). These tests hold that shortcut to the independent path, `sink`'s
// stretch-by-stretch integration of the same law (sinking::run_sink with the mobility), check
// that the fit recovers C under the law that made the data and prefers that law by AIC, and
// that what it cannot do (the inertial model, n under a law that depends on n) is refused with
// the reason.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lab_scene.hpp"
#include "liquefy/core/error.hpp"
#include "liquefy/fit/drag_fit.hpp"
#include "liquefy/motion/baseline.hpp"
#include "liquefy/motion/record_law.hpp"
#include "liquefy/motion/synthetic.hpp"
#include "liquefy/physics/isostasy.hpp"
#include "liquefy/physics/mobility.hpp"
#include "liquefy/physics/thresholds.hpp"
#include "liquefy/sinking/sink.hpp"

using namespace liquefy;
using namespace liquefy::fit;

namespace {

using liquefy::test::lab_base;

double peak(const std::vector<double>& x) {
  double p = 0.0;
  for (double v : x) p = std::max(p, std::abs(v));
  return p;
}

// A synthetic record (Kanai-Tajimi noise under a Saragoni-Hart envelope, 4 s): strong in its
// first half, fading after, so both laws vary along it.
motion::GroundMotion record(double pga_g, std::uint64_t seed) {
  motion::SynthOptions o;
  o.pga_g = pga_g;
  o.duration = 4.0;
  o.seed = seed;
  o.f0 = 5.0;
  return motion::synthesize(o).motion;
}

// A record-driven run with no data yet: its times every 4th sample of the record, the header
// a DEM run under the record would have (the equivalent sine's PGV and frequency).
ReferenceRun record_run(const motion::GroundMotion& rec, const std::string& name) {
  const double pga = peak(rec.a), pgv = peak(motion::baseline_correct(rec).v);
  analysis::Trajectory t;
  t.source = name;
  t.header.pgv = pgv;
  t.header.frequency = physics::implied_sine(pga, pgv).frequency;
  t.header.porosity = 0.355, t.header.h0 = 0.0086;
  for (std::size_t k = 0; k < rec.size(); k += 4) t.t.push_back(rec.time(k) - rec.t0);
  t.chi.assign(t.t.size(), 0.0);
  return make_reference_run(lab_base(), t, std::nullopt, rec);
}

// chi at the run's times as `sink` integrates the law: the run's scene with the drag, the
// record's mobility, stretch by stretch, a point at every sample.
std::vector<double> sink_chi(const ReferenceRun& run, const DragModel& d, const std::string& model,
                             std::string_view law) {
  physics::Scene s = run.scene;
  s.drag = {"pgv", d.constant, d.pgv_exponent, d.pgv_reference, std::nullopt, std::nullopt};
  s.shaking->duration = run.record->duration();
  sinking::SinkOptions o;
  o.model = model;
  o.integrator = "cvode-bdf";
  o.integrator_options.rtol = 1e-10;
  const auto th = physics::compute_thresholds(s.medium, s.intruder.shape, s.intruder.density, s.intruder.initial_depth);
  const auto mob = motion::record_mobility(law, *run.record, {th.gamma_hl, s.drag});
  const auto r = sinking::run_sink(s, o, mob);
  EXPECT_TRUE(r.integrated);
  const auto& in = s.intruder;
  const double v_inf = physics::isostatic_volume(in.shape, in.density, physics::effective_density(s.medium));
  const double v0 = physics::immersed_volume(in.shape, in.initial_depth);
  std::vector<double> chi;
  for (double tq : run.trajectory.t) {
    const auto k = static_cast<std::size_t>(std::llround(tq / run.record->dt));
    EXPECT_NEAR(r.result.t.at(k), tq, 1e-9);
    chi.push_back(physics::normalized_emerged_volume(in.shape, v_inf, v0, r.result.h.at(k)));
  }
  return chi;
}

}  // namespace

TEST(RecordFit, MobileTimesIntegrateTheMobility) {
  // m = 1 on [0, 0.1), 0 on [0.1, 0.2), 0.5 on [0.2, 0.3), 0 after: by hand.
  physics::Mobility m;
  m.dt = 0.1;
  m.t0 = 7.0;  // the record's own clock: not subtracted (t is time since shaking started)
  m.factor = {1.0, 0.0, 0.5};
  const std::vector<double> t{-1.0, 0.0, 0.05, 0.1, 0.15, 0.25, 0.3, 0.5};
  const std::vector<double> want{0.0, 0.0, 0.05, 0.1, 0.1, 0.125, 0.15, 0.15};
  const auto got = physics::mobile_times(m, t);
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(got[i], want[i], 1e-15) << "t = " << t[i];
}

// The tolerance: both paths integrate the same ODE at rtol 1e-9 (the fit) and 1e-10 (sink),
// the fit's model_chi interpolating a 1000-point solve by cubic Hermite ((dt / t_half)^4 / 384
// of the sinking, ~1e-10 here), sink restarting at each stretch of constant mobility. chi
// moves by ~1e-3 for a 1 % change of C on these runs, so 1e-6 is far inside any real error.
TEST(RecordFit, TheTimeWarpEqualsSinksIntegrationOfTheLaw) {
  const auto run = record_run(record(0.3, 3), "synthetic_record.csv");
  const DragModel d{0.05, 1.0, 0.01, 1.0};
  const auto th = physics::compute_thresholds(run.scene.medium, run.scene.intruder.shape, run.scene.intruder.density,
                                              run.scene.intruder.initial_depth);
  for (const auto& law : motion::record_laws()) {
    // The record must make each law vary: neither rigid nor fluid throughout.
    const auto mob = motion::record_mobility(law.name, *run.record, {th.gamma_hl, run.scene.drag});
    ASSERT_GT(mob.fluid_time(), 0.2 * mob.duration()) << law.name;
    ASSERT_LT(*std::min_element(mob.factor.begin(), mob.factor.end()), 0.5) << law.name;
    for (auto model : {sinking::Model::overdamped, sinking::Model::linear}) {
      const std::string name(sinking::model_names.name(model));
      SCOPED_TRACE(std::string(law.name) + ", " + name);
      const auto want = sink_chi(run, d, name, law.name);
      const auto direct = model_chi(run, d, model, {1e-9, 0.0, 100000}, law.name);
      const auto rescaled = model_response(run, d, model, {0.03, 1.0, 0.01, 1.0}, {1e-9, 0.0, 100000}, law.name).chi;
      double worst = 0.0, moved = 0.0;
      for (std::size_t q = 0; q < want.size(); ++q) {
        worst = std::max({worst, std::abs(direct[q] - want[q]), std::abs(rescaled[q] - want[q])});
        moved = std::max(moved, 1.0 - want[q]);
      }
      EXPECT_GT(moved, 0.3) << "the run sinks";
      EXPECT_LT(worst, 1e-6);
    }
  }
}

TEST(RecordFit, RecoversCUnderTheLawThatMadeTheDataAndPrefersItByAic) {
  // Two records, two seeds of noise 0.005 on chi (a DEM run's scatter after smoothing), made
  // under the gated law with C = 0.2 m (t_half ~1 s: the sinking spans the records' strong
  // phase, where the laws differ).
  const DragModel truth{0.2, 1.0, 0.01, 1.0};
  std::vector<ReferenceRun> runs;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.005);
  for (auto [pga, seed] : {std::pair{0.3, 3u}, std::pair{0.5, 4u}}) {
    auto run = record_run(record(pga, seed), "synthetic_" + fmt(pga) + "g.csv");
    run.trajectory.chi = sink_chi(run, truth, "overdamped", "threshold-gated");
    for (auto& c : run.trajectory.chi) c += noise(rng);
    runs.push_back(std::move(run));
  }
  FitOptions o;
  o.model = sinking::Model::overdamped;
  o.record_law = "threshold-gated";
  o.leave_one_out = false;
  const auto r = fit_drag(runs, o);
  ASSERT_TRUE(r.converged()) << r.summary();
  EXPECT_EQ(r.record_law, "threshold-gated");
  EXPECT_EQ(r.record_runs, 2);
  const auto* c = r.estimate(Parameter::constant);
  ASSERT_TRUE(c && c->se);
  // ~200 points per run at noise 0.005: the s.e. is a fraction of a percent.
  EXPECT_NEAR(r.drag.constant, truth.constant, 0.01 * truth.constant) << r.summary();
  EXPECT_NEAR(r.drag.constant, truth.constant, 3.0 * *c->se) << r.summary();
  EXPECT_NEAR(r.rms_misfit, 0.005, 0.001) << "the misfit is the noise";

  const auto scores = compare_models(runs, o);
  const ModelScore *gated = nullptr, *envelope = nullptr;
  for (const auto& s : scores) {
    EXPECT_NE(s.model, sinking::Model::inertial) << "not fitted under a record law";
    EXPECT_FALSE(s.record_law.empty());
    if (s.model == sinking::Model::overdamped && s.method == FitMethod::lm)
      (s.record_law == "threshold-gated" ? gated : envelope) = &s;
  }
  ASSERT_TRUE(gated && envelope && gated->error.empty() && envelope->error.empty());
  EXPECT_LT(gated->aic, envelope->aic - 10.0) << comparison_table(scores);
  EXPECT_NE(comparison_table(scores).find("record law"), std::string::npos);
}

TEST(RecordFit, TheInertialModelAndALawsOwnExponentAreRefusedWithTheReason) {
  std::vector<ReferenceRun> runs{record_run(record(0.3, 3), "synthetic_record.csv")};
  runs[0].trajectory.chi = sink_chi(runs[0], {0.05, 1.0, 0.01, 1.0}, "overdamped", "pgv-envelope");
  FitOptions o;  // inertial by default
  o.leave_one_out = false;
  try {
    fit_drag(runs, o);
    FAIL() << "the inertial model must be refused under a record";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("synthetic_record.csv"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("overdamped or linear"), std::string::npos) << e.what();
  }
  o.model = sinking::Model::overdamped;
  o.fit_exponent = true;  // pgv-envelope's mobility depends on n
  try {
    fit_drag(runs, o);
    FAIL() << "n under pgv-envelope must be refused";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("fit_exponent"), std::string::npos) << e.what();
  }
  o.record_law = "threshold-gated";  // no n in its mobility: n is fitted through the time scale
  EXPECT_NO_THROW(fit_drag(runs, o));
  o.record_law = "pgv-envelop";
  EXPECT_NE(o.problems().size(), 0u);
}
