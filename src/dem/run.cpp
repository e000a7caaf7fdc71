#include "liquefy/dem/run.hpp"

#include <algorithm>
#include <cmath>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <tuple>

#include "liquefy/core/error.hpp"
#include "liquefy/core/units.hpp"
#include "liquefy/physics/isostasy.hpp"
#include "liquefy/physics/medium.hpp"

namespace liquefy::dem {
namespace {

constexpr std::uint64_t run_magic = 0x346e75722d71696cull;  // "liq-run4": the acceleration statistic's state
// "liq-run5": a run under a record, the record's hash after the shaking (a sine run stays liq-run4,
// so that its checkpoints from before records still resume).
constexpr std::uint64_t run_magic_record = 0x356e75722d71696cull;
// Older formats: "liq-run1" (no rest state), "liq-run2" (rows without h_level), "liq-run3"
// (no in-run acceleration statistic: it cannot be rebuilt from the rows).
constexpr std::uint64_t run_magic_v1 = 0x316e75722d71696cull, run_magic_v2 = 0x326e75722d71696cull,
                        run_magic_v3 = 0x336e75722d71696cull;

EngineConfig engine_config(const DemScene& s, int threads) {
  EngineConfig cfg;
  cfg.law = s.law();
  cfg.dt = s.dt();
  cfg.thickness = s.l();
  cfg.fluid_density = s.fluid_density;
  cfg.box.width = s.box_width;
  cfg.box.floor_moves = s.floor_moves;
  cfg.threads = threads;
  return cfg;
}

double rho_eff(const DemScene& s, double porosity) {
  physics::Medium m;
  m.grain_density = s.grain_density;
  m.fluid_density = s.fluid_density;
  m.porosity = porosity;
  m.saturated = s.saturated;
  return physics::effective_density(m);
}

// The walls' drive for the run's shaking, starting at engine time t0.
WallDrive drive(const ShakeSpec& shake, double t0) {
  if (shake.record) return {0.0, 0.0, t0, true, shake.record};
  return {shake.amplitude, 2.0 * pi * shake.frequency, t0, shake.amplitude > 0.0, nullptr};
}

// PGA (m/s^2) and PGV (m/s) of what the walls do over the run's duration.
std::pair<double, double> wall_peaks(const ShakeSpec& shake) {
  if (!shake.record) {
    const double omega = 2.0 * pi * shake.frequency;
    return {shake.amplitude * omega * omega, shake.amplitude * omega};
  }
  // Over the samples the run reaches (a run cut short of its record saw only those).
  const auto& r = *shake.record;
  const std::size_t n =
      std::min(r.a.size(), static_cast<std::size_t>(std::floor(shake.duration / r.dt * (1.0 + 1e-12))) + 1);
  double pga = 0.0, pgv = 0.0;
  for (std::size_t k = 0; k < n; ++k) pga = std::max(pga, std::abs(r.a[k])), pgv = std::max(pgv, std::abs(r.v[k]));
  return {pga, pgv};
}

}  // namespace

DemRun::DemRun(const DemScene& scene, const ShakeSpec& shake, Engine engine)
    : scene_(scene), shake_(shake), engine_(std::move(engine)) {}

DemRun::DemRun(const DemScene& scene, const Bed& bed, const ShakeSpec& shake, int threads, const Progress& progress)
    : DemRun(scene, shake, Engine(engine_config(scene, threads), bed.grains)) {
  if (shake.record)
    if (const std::string bad = shake.record->problem(); !bad.empty())
      throw ConfigError("", "shaking.record", "cannot drive the walls: " + bad);
  water_level_ = bed.water_level;
  porosity_ = bed.porosity;
  notes_ = bed.notes;
  // Water up to the top layer, then the intruder hung at the middle of the surface, just
  // clear of the grains below it, and released at rest.
  if (scene.saturated) engine_.set_water_level(water_level_);
  Particles& p = engine_.mutable_particles();
  const double xb = 0.5 * scene.box_width, rb = scene.intruder_radius;
  double yb = water_level_ + rb;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double dx = std::abs(p.x[i] - xb), reach = rb + p.r[i];
    if (dx < reach) yb = std::max(yb, p.y[i] + std::sqrt(reach * reach - dx * dx) + 1e-3 * p.r[i]);
  }
  p.add(xb, yb, rb, scene.intruder_density, scene.l());
  if (progress) progress("settling the intruder", 0.0, 0.0);
  std::optional<Instability> failure;
  SettleEnergies e;
  rest_.rested = settle(engine_, scene, scene.settle_time, settle_particle_steps_, failure,
                        engine_.particles().size() - 1, scene.rest_energy, &e);
  if (failure) throw NumericalError("dem", "settle intruder", "unstable", failure->t, failure->str());
  rest_.intruder_ke = e.watched;
  rest_.intruder_threshold = e.watched_threshold;
  rest_.grains_ke = e.grains;
  rest_.grains_threshold = e.grains_threshold;
  rest_.settle_time = e.time;
  rest_.packing_unrested_rows = bed.unrested_rows;
  if (!rest_.rested) notes_.push_back("the intruder did not come to rest before shaking: " + rest_.str());

  engine_.set_shaking(drive(shake, engine_.time()));
  shake_step0_ = engine_.step_count();
  steps_per_row_ = std::max(1L, std::lround(scene.output_interval / scene.dt()));
  // The G.E.L. statistic: the intruder's vertical velocity every 1e-4 s of shaking (the
  // paper's recording interval), a fixed interval independent of output_interval.
  steps_per_sample_ = std::max(1L, std::lround(accel_sample_interval / scene.dt()));
  std::vector<double> windows{scene.accel_window};
  windows.insert(windows.end(), std::begin(accel_sensitivity_windows), std::end(accel_sensitivity_windows));
  accel_ = AccelSampler(static_cast<double>(steps_per_sample_) * scene.dt(), windows);
  sample_accel();
  h0_ = depths().first;
  if (!surface_beside(engine_.particles(), engine_.particles().size() - 1, scene.grain_radius, engine_.wall_offset(),
                      engine_.wall_offset() + scene.box_width))
    notes_.push_back("no grain within 3 intruder radii beside the intruder: h is measured from the water level");
  record();
}

std::string RestState::str() const {
  const auto cmp = [](double e, double threshold) {
    return fmt(e, 3) + " J " + (e < threshold ? "< " : ">= ") + "threshold " + fmt(threshold, 3) + " J";
  };
  return "the intruder's kinetic energy " + cmp(intruder_ke, intruder_threshold) + ", the grains' " +
         cmp(grains_ke, grains_threshold) + " after " + fmt(settle_time, 4) + " s of settling";
}

double DemRun::shake_time() const {
  return static_cast<double>(engine_.step_count() - shake_step0_) * engine_.config().dt;
}

bool DemRun::done() const { return shake_time() >= shake_.duration * (1.0 - 1e-12); }

std::pair<double, double> DemRun::depths() const {
  const auto& p = engine_.particles();
  const std::size_t b = p.size() - 1;  // the intruder is the last particle
  const double bottom = p.y[b] - p.r[b];
  const double left = engine_.wall_offset();  // the box moves with the shaking
  const double surface =
      surface_beside(p, b, scene_.grain_radius, left, left + scene_.box_width).value_or(water_level_);
  return {surface - bottom, water_level_ - bottom};
}

void DemRun::record() {
  const auto& p = engine_.particles();
  const std::size_t b = p.size() - 1;  // the intruder is the last particle
  DemRow row;
  row.t = shake_time();
  row.x = p.x[b];
  row.y = p.y[b];
  std::tie(row.h, row.h_level) = depths();
  const physics::Shape disc = physics::Shape::disc(p.r[b]);
  const double v_inf = physics::isostatic_volume(disc, p.density[b], rho_eff(scene_, porosity_));
  row.chi = physics::normalized_emerged_volume(disc, v_inf, physics::immersed_volume(disc, h0_), row.h);
  row.vx = p.vx[b];
  row.vy = p.vy[b];
  row.box_x = engine_.wall_offset();
  // Acceleration: velocity differenced over the window (at least one output interval), so
  // the contact-force noise of single steps does not enter (DESIGN.md, trap 1).
  const auto lag = static_cast<std::size_t>(std::max(1L, std::lround(scene_.accel_window / scene_.output_interval)));
  if (!rows_.empty()) {
    const DemRow& old = rows_[rows_.size() >= lag ? rows_.size() - lag : 0];
    const double span = row.t - old.t;
    row.ax = (row.vx - old.vx) / span;
    row.ay = (row.vy - old.vy) / span;
  }
  rows_.push_back(row);
}

void DemRun::sample_accel() { accel_.add(engine_.particles().vy.back()); }  // the intruder is the last particle

std::optional<Instability> DemRun::advance(double seconds) {
  const double dt = engine_.config().dt;
  const long end_step = shake_step0_ + std::lround(shake_.duration / dt);
  const long stop = std::min(end_step, engine_.step_count() + std::max(1L, std::lround(seconds / dt)));
  while (engine_.step_count() < stop) {
    const long into = engine_.step_count() - shake_step0_;
    const long next_row = (into / steps_per_row_ + 1) * steps_per_row_;
    const long next_sample = (into / steps_per_sample_ + 1) * steps_per_sample_;
    const long n = std::min(stop, shake_step0_ + std::min(next_row, next_sample)) - engine_.step_count();
    if (auto failure = engine_.advance(n)) return failure;
    const long done = engine_.step_count() - shake_step0_;
    if (done % steps_per_sample_ == 0) sample_accel();
    if (done % steps_per_row_ == 0 || engine_.step_count() == end_step) record();
  }
  return std::nullopt;
}

DemSummary DemRun::summary() const {
  DemSummary s;
  s.water_level = water_level_;
  s.porosity = porosity_;
  s.rho_eff = rho_eff(scene_, porosity_);
  s.h0 = h0_;
  s.h_final = rows_.back().h;
  s.h0_level = rows_.front().h_level;
  s.h_final_level = rows_.back().h_level;
  s.chi_final = rows_.back().chi;
  const auto [pga, pgv] = wall_peaks(shake_);
  s.gamma = pga / standard_gravity;
  s.pgv = pgv;
  const auto& p = engine_.particles();
  s.h_iso = physics::isostatic_depth(physics::Shape::disc(p.r.back()), p.density.back(), s.rho_eff);
  if (s.h_iso) s.h_final_over_iso = s.h_final / *s.h_iso;
  s.dt = engine_.config().dt;
  s.particle_steps = settle_particle_steps_ + (engine_.step_count() - shake_step0_) * static_cast<long>(p.size());
  s.rest = rest_;
  s.accel.sd = accel_.sd(0);
  s.accel.window = accel_.window(0);
  s.accel.sample_interval = accel_.interval();
  s.accel.accelerations = static_cast<long>(accel_.stats(0).n);
  for (std::size_t k = 1; k < accel_.windows(); ++k) {
    s.accel.windows.push_back(accel_.window(k));
    s.accel.sds.push_back(accel_.sd(k));
  }
  s.notes = notes_;
  return s;
}

void DemRun::save(std::ostream& out) const {
  auto put = [&](const auto& v) { out.write(reinterpret_cast<const char*>(&v), sizeof v); };
  put(shake_.record ? run_magic_record : run_magic);
  put(scene_.run_key());
  // Field by field (the bytes of the three-double struct the format had before records).
  put(shake_.amplitude);
  put(shake_.frequency);
  put(shake_.duration);
  if (shake_.record) put(shake_.record->fnv1a64);
  put(water_level_);
  put(porosity_);
  put(h0_);
  put(shake_step0_);
  put(steps_per_row_);
  put(steps_per_sample_);
  put(settle_particle_steps_);
  // Field by field: the struct's padding is not state.
  put(static_cast<std::uint8_t>(rest_.rested));
  for (double v :
       {rest_.intruder_ke, rest_.intruder_threshold, rest_.grains_ke, rest_.grains_threshold, rest_.settle_time})
    put(v);
  put(rest_.packing_unrested_rows);
  const std::uint64_t n = rows_.size();
  put(n);
  out.write(reinterpret_cast<const char*>(rows_.data()), static_cast<std::streamsize>(n * sizeof(DemRow)));
  const std::uint64_t nn = notes_.size();
  put(nn);
  for (const auto& note : notes_) {
    const std::uint64_t len = note.size();
    put(len);
    out.write(note.data(), static_cast<std::streamsize>(len));
  }
  accel_.save(out);
  engine_.save(out);
}

DemRun DemRun::restore(const DemScene& scene, const ShakeSpec& shake, int threads, std::istream& in) {
  auto get = [&](auto& v) {
    if (!in.read(reinterpret_cast<char*>(&v), sizeof v)) throw std::runtime_error("truncated checkpoint");
  };
  std::uint64_t magic = 0, key = 0;
  get(magic);
  if (magic == run_magic_v1 || magic == run_magic_v2 || magic == run_magic_v3)
    throw std::runtime_error(std::string("a checkpoint of an older liquefy (format ") +
                             (magic == run_magic_v1   ? "liq-run1, without the rest state"
                              : magic == run_magic_v2 ? "liq-run2, without h_level"
                                                      : "liq-run3, without the in-run acceleration statistic") +
                             ")");
  if (magic != run_magic && magic != run_magic_record) throw std::runtime_error("not a liquefy DEM checkpoint");
  get(key);
  double amplitude = 0.0, frequency = 0.0, duration = 0.0;
  std::uint64_t record_hash = 0;
  get(amplitude);
  get(frequency);
  get(duration);
  if (magic == run_magic_record) get(record_hash);
  const bool same_record = (magic == run_magic_record) == static_cast<bool>(shake.record) &&
                           (!shake.record || record_hash == shake.record->fnv1a64);
  if (key != scene.run_key() || amplitude != shake.amplitude || frequency != shake.frequency ||
      duration != shake.duration || !same_record)
    throw std::runtime_error("the checkpoint belongs to another scene or shaking");
  // A placeholder engine, overwritten by the saved state.
  Particles one;
  one.add(0.0, 1.0, scene.grain_radius, scene.grain_density, scene.l());
  DemRun run(scene, shake, Engine(engine_config(scene, threads), one));
  get(run.water_level_);
  get(run.porosity_);
  get(run.h0_);
  get(run.shake_step0_);
  get(run.steps_per_row_);
  get(run.steps_per_sample_);
  if (run.steps_per_row_ < 1 || run.steps_per_sample_ < 1) throw std::runtime_error("corrupt checkpoint");
  get(run.settle_particle_steps_);
  std::uint8_t rested = 1;
  get(rested);
  run.rest_.rested = rested != 0;
  for (double* v : {&run.rest_.intruder_ke, &run.rest_.intruder_threshold, &run.rest_.grains_ke,
                    &run.rest_.grains_threshold, &run.rest_.settle_time})
    get(*v);
  get(run.rest_.packing_unrested_rows);
  std::uint64_t n = 0;
  get(n);
  if (n > (1ull << 32)) throw std::runtime_error("corrupt checkpoint");
  run.rows_.resize(n);
  if (!in.read(reinterpret_cast<char*>(run.rows_.data()), static_cast<std::streamsize>(n * sizeof(DemRow))))
    throw std::runtime_error("truncated checkpoint");
  std::uint64_t nn = 0;
  get(nn);
  if (nn > 1000) throw std::runtime_error("corrupt checkpoint");
  for (std::uint64_t k = 0; k < nn; ++k) {
    std::uint64_t len = 0;
    get(len);
    if (len > 100000) throw std::runtime_error("corrupt checkpoint");
    std::string note(len, '\0');
    if (!in.read(note.data(), static_cast<std::streamsize>(len))) throw std::runtime_error("truncated checkpoint");
    run.notes_.push_back(std::move(note));
  }
  run.accel_.load(in);
  if (run.accel_.windows() != 1 + std::size(accel_sensitivity_windows))
    throw std::runtime_error("corrupt checkpoint (acceleration windows)");
  run.engine_.load(in);
  if (shake.record) {  // the record is input, not state (engine.hpp): given back here
    WallDrive d = run.engine_.config().shaking;
    d.record = shake.record;
    run.engine_.set_shaking(d);
  }
  return run;
}

}  // namespace liquefy::dem
