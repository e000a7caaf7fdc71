#include "liquefy/io/dem_shaking.hpp"

#include <cmath>
#include <memory>
#include <utility>

#include "liquefy/core/hash.hpp"
#include "liquefy/core/units.hpp"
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
