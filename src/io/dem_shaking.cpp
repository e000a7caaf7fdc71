#include "liquefy/io/dem_shaking.hpp"

#include <cmath>
#include <filesystem>
#include <memory>
#include <utility>

#include "liquefy/core/hash.hpp"
#include "liquefy/core/units.hpp"
#include "liquefy/io/motion_reader.hpp"
#include "liquefy/motion/baseline.hpp"
#include "liquefy/motion/intensity.hpp"
#include "liquefy/physics/mobility.hpp"

namespace liquefy::io {

namespace {
std::uint64_t samples_hash(const motion::GroundMotion& m) {
  Fnv1a h;
  h.value(m.dt).value(m.t0);
  for (double a : m.a) h.value(a);
  return h.digest();
}
}  // namespace

dem::WallRecord wall_record(const motion::GroundMotion& prepared) {
  const motion::CorrectedMotion c = motion::baseline_correct(prepared);
  dem::WallRecord r;
  r.dt = prepared.dt;
  r.a = c.motion.a;
  r.v = c.v;
  r.d = c.d;
  r.fnv1a64 = samples_hash(prepared);
  return r;
}

analysis::RunMotion run_motion(const SceneRecord& rec) {
  const motion::GroundMotion& m = rec.prepared.motion;
  const motion::IntensityMeasures im = motion::intensity_measures(m);
  analysis::RunMotion out;
  out.file = rec.path;
  out.fnv1a64 = samples_hash(m);
  out.factor = rec.prepared.factor;
  out.window = rec.prepared.window;
  out.samples = static_cast<long>(m.size());
  out.dt = m.dt;
  out.pga = im.pga, out.pgv = im.pgv, out.arias = im.arias, out.d5_95 = im.d5_95.duration;
  return out;
}

motion::GroundMotion run_record(const analysis::RunHeader& h) {
  namespace k = analysis::header_key;
  if (!h.motion) throw ConfigError(h.source, k::motion_file, "is missing: the run was not driven by a record");
  const analysis::RunMotion& m = *h.motion;
  const std::string at = h.where(k::motion_file);
  LoadedMotion loaded;
  try {
    loaded = read_motion(m.file);
  } catch (const Error& e) {
    const bool missing = !std::filesystem::exists(m.file);
    throw ConfigError(at, k::motion_file,
                      "= " + m.file + ": the record that drove the run cannot be read again (" + e.what() + ")" +
                          (missing ? "; run from where the run was made, so that its path resolves" : ""));
  }
  motion::MotionCut cut;
  if (m.window == "d5-95") {
    cut.d5_95 = true;
  } else if (m.window == "start-end") {
    // Only the window's length is in the header: one that began at the first sample rebuilds.
    cut.start = loaded.motion.t0;
    cut.end = loaded.motion.t0 + static_cast<double>(m.samples - 1) * m.dt;
  } else if (m.window != "none") {
    throw ConfigError(h.where(k::motion_hash), "motion.window",
                      "= " + m.window + " is not a window: none | start-end | d5-95");
  }
  cut.scale = m.factor;
  motion::PreparedMotion p;
  try {
    p = motion::prepare(loaded.motion, cut);
  } catch (const Error& e) {
    throw ConfigError(at, k::motion_file, "= " + m.file + " cannot be cut as the run's header says: " + e.what());
  }
  const motion::GroundMotion& g = p.motion;
  auto differs = [&](std::string what) {
    return ConfigError(h.where(k::motion_hash), k::motion_hash,
                       "= 0x" + hex16(m.fnv1a64) + ": " + m.file + " cut (" + m.window + ") and scaled (x " +
                           fmt(m.factor, 9) + ") is not the record that drove the run: " + what +
                           " (the file changed, or a start-end window began after its first sample)");
  };
  if (static_cast<long>(g.size()) != m.samples || std::abs(g.dt - m.dt) > 1e-9 * m.dt)
    throw differs(std::to_string(g.size()) + " samples at dt = " + fmt(g.dt) + " s, the header's " +
                  std::to_string(m.samples) + " at " + fmt(m.dt) + " s");
  if (samples_hash(g) == m.fnv1a64) return g;
  const auto im = motion::intensity_measures(g);
  auto close = [](double a, double b) { return std::abs(a - b) <= 1e-6 * std::max(std::abs(b), 1e-300); };
  if (!close(im.pga, m.pga) || !close(im.pgv, m.pgv))
    throw differs("PGA " + fmt(im.pga, 9) + " m/s^2 and PGV " + fmt(im.pgv, 9) + " m/s, the header's " + fmt(m.pga, 9) +
                  " and " + fmt(m.pgv, 9));
  return g;
}

namespace {

// Under a record: its duration unless --duration; the sine's flags are refused.
dem::ShakeSpec record_shaking(const SceneRecord& rec, const DemShakingOverrides& o, const std::string& prefix,
                              std::vector<ConfigProblem>& problems) {
  const std::pair<const char*, bool> sine_flags[] = {
      {"amplitude", o.amplitude.has_value()}, {"gamma", o.gamma.has_value()}, {"frequency", o.frequency.has_value()}};
  for (const auto& [flag, given] : sine_flags)
    if (given)
      problems.push_back({"", prefix + flag,
                          std::string("does not apply to a record (") + rec.path +
                              " drives the walls): scale it with shaking.scale or shaking.target_pga (g), cut it with "
                              "shaking.start, shaking.end or shaking.window = \"d5-95\""});
  dem::ShakeSpec shake;
  const auto record = std::make_shared<const dem::WallRecord>(wall_record(rec.prepared.motion));
  shake.duration = o.duration.value_or(record->duration());
  if (!(shake.duration > 0 && shake.duration <= 1e7))
    problems.push_back({"", prefix + "duration", "= " + fmt(shake.duration) + " violates 0 < duration <= 1e7"});
  // The record's equivalent sine (physics/mobility.hpp implied_sine), for reports.
  const physics::Shaking sine = physics::implied_sine(rec.pga, rec.pgv);
  shake.amplitude = sine.amplitude;
  shake.frequency = sine.frequency;
  shake.record = record;
  return shake;
}

}  // namespace

dem::ShakeSpec dem_shaking(const LoadedScene& loaded, const DemShakingOverrides& o, const std::string& prefix,
                           std::vector<ConfigProblem>& problems) {
  if (loaded.record) return record_shaking(*loaded.record, o, prefix, problems);
  const auto& sh = loaded.scene.shaking;
  dem::ShakeSpec shake;
  const double f = o.frequency.value_or(sh ? sh->frequency : 0.0);
  const double d = o.duration.value_or(sh ? sh->duration.value_or(0.0) : 0.0);
  if (!(f > 0 && std::isfinite(f)))
    problems.push_back({"", prefix + "frequency", "is required (Hz, > 0): give it or [shaking] frequency"});
  if (!(d > 0 && d <= 1e7))
    problems.push_back(
        {"", prefix + "duration", "is required (s, 0 < duration <= 1e7): give it or [shaking] duration"});
  if (o.amplitude && o.gamma)
    problems.push_back({"", prefix + "gamma", "and " + prefix + "amplitude both given: give one"});
  if (o.amplitude && !(*o.amplitude >= 0))
    problems.push_back({"", prefix + "amplitude", "= " + fmt(*o.amplitude) + " violates amplitude >= 0"});
  if (o.gamma && !(*o.gamma >= 0))
    problems.push_back({"", prefix + "gamma", "= " + fmt(*o.gamma) + " violates gamma >= 0"});
  shake.frequency = f;
  shake.duration = d;
  const double omega = 2.0 * pi * shake.frequency;
  if (o.gamma)
    shake.amplitude = *o.gamma * standard_gravity / (omega * omega);
  else if (o.amplitude)
    shake.amplitude = *o.amplitude;
  else if (sh)
    shake.amplitude = sh->amplitude;
  return shake;
}

}  // namespace liquefy::io
