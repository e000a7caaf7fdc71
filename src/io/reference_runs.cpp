#include "liquefy/io/reference_runs.hpp"

#include <filesystem>

#include "liquefy/analysis/run_analysis.hpp"
#include "liquefy/core/error.hpp"
#include "liquefy/core/units.hpp"
#include "liquefy/io/dem_shaking.hpp"
#include "liquefy/io/run_header.hpp"
#include "liquefy/io/trajectory_reader.hpp"

namespace liquefy::io {
namespace fs = std::filesystem;

namespace {

// What a calibration depends on besides each run's own porosity, shaking and h0: the grains,
// the fluid and the intruder (fit::run_scene keeps these from the base scene).
bool same_grains_and_intruder(const physics::Scene& a, const physics::Scene& b) {
  const auto& ma = a.medium;
  const auto& mb = b.medium;
  const auto& ia = a.intruder;
  const auto& ib = b.intruder;
  return ma.grain_density == mb.grain_density && ma.fluid_density == mb.fluid_density && ma.friction == mb.friction &&
         ma.saturated == mb.saturated && ia.density == ib.density && ia.shape.kind == ib.shape.kind &&
         ia.shape.radius == ib.shape.radius && ia.shape.width == ib.shape.width && ia.shape.length == ib.shape.length &&
         ia.shape.height == ib.shape.height;
}

}  // namespace

ReferenceRuns load_reference_runs(const std::vector<std::string>& files, const ReferenceRunsOptions& options) {
  // Read and classify every run: only H.L. runs are fitted (the drag law is calibrated there).
  std::vector<analysis::Trajectory> hl;
  std::vector<std::string> hl_files, skipped;
  std::vector<std::optional<double>> measured;
  std::vector<ConfigProblem> unrested;  // every such run at once, with records that do not rebuild
  std::vector<std::optional<motion::GroundMotion>> records;
  for (const auto& f : files) {
    auto t = io::read_trajectory_csv(f);
    if (auto bad = analysis::unrested_problem(t); bad && !options.allow_unrested) {
      unrested.push_back(*bad);
      continue;
    }
    std::optional<motion::GroundMotion> record;
    if (t.header.motion) {
      try {
        record = run_record(t.header);
      } catch (const ConfigError& e) {  // whatever its regime: say so, not "not H.L."
        for (const auto& p : e.problems()) unrested.push_back(p);
        continue;
      }
    }
    const auto cond = analysis::run_conditions(t);
    const auto cls = analysis::classify_trajectory(t);
    if (!cls.is(physics::Regime::hl)) {
      skipped.push_back(f + ": " + cls.label() + " (chi drop " + fmt(cls.chi_drop, 3) + ", acceleration s.d. " +
                        fmt(cls.accel_sd, 3) + " m/s^2), not H.L.");
      continue;
    }
    if (!cond.saturated) {
      skipped.push_back(f + ": dry bed (bed.saturated = false): no isostasy to sink towards");
      continue;
    }
    std::optional<double> th;
    if (auto it = options.half_lives.find(fs::path(f).lexically_normal().string()); it != options.half_lives.end()) {
      th = it->second;
    } else {
      try {
        // About isostasy, runs that level off short of it have no straight ln H and drop out.
        analysis::AnalysisOptions about;
        about.h_inf_from_final = options.half_life_about_final_depth;
        about.laws = false;  // the cross-check needs the half-life alone
        const auto a = analysis::analyze_trajectory(t, about);
        if (a.half_life.ok()) th = a.half_life.t_half;
      } catch (const ConfigError&) {
        // No half-life without h_iso: the cross-check skips the run, the fit does not need it.
      }
    }
    hl.push_back(std::move(t));
    hl_files.push_back(f);
    measured.push_back(th);
    records.push_back(std::move(record));
  }
  if (!unrested.empty()) throw ConfigError(std::move(unrested));
  if (hl.empty()) {
    std::string why;
    for (const auto& s : skipped) why += "\n  " + s;
    throw ConfigError("", "paths", "hold no H.L. run to fit (" + std::to_string(files.size()) + " file(s)):" + why);
  }

  // The scene: --scene; else each run's own effective scene (its header's block, so the scene
  // file is not needed), or for runs written before the block the scene file they name. One
  // calibration is for one intruder and grains: the runs must agree on those.
  io::LoadedScene loaded;
  std::vector<physics::Scene> bases;
  if (!options.scene.empty()) {
    loaded = io::load_scene(options.scene);
    bases.assign(hl.size(), loaded.scene);
  } else {
    std::string scene_path, first_described;
    std::map<std::string, io::LoadedScene> by_path;
    std::optional<std::size_t> first;
    for (std::size_t i = 0; i < hl.size(); ++i) {
      std::optional<io::LoadedScene> own = io::run_scene_of(hl[i].header);
      std::string named;  // how the message names this run's scene
      if (own) {
        named = io::describe_scene(*own) + " (its effective scene)";
      } else {
        const auto it = hl[i].meta.find("scene");
        if (it == hl[i].meta.end())
          throw ConfigError(hl_files[i], "scene", "is not in the header: give --scene SCENE (the intruder and grains)");
        if (scene_path.empty())
          scene_path = it->second;
        else if (it->second != scene_path)
          throw ConfigError(
              hl_files[i], "scene",
              "= '" + it->second + "' differs from '" + scene_path + "' of the other runs: give --scene SCENE");
        auto at = by_path.find(it->second);
        if (at == by_path.end()) at = by_path.emplace(it->second, io::load_scene(it->second)).first;
        own = at->second;
        named = "'" + it->second + "'";
      }
      if (first && !same_grains_and_intruder(own->scene, bases[*first]))
        throw ConfigError(hl_files[i], "scene",
                          "= " + named + " differs from " + first_described +
                              " of the other runs in its grains or intruder: give --scene SCENE");
      if (!first) {
        first = i;
        first_described = named;
        loaded = *own;
        if (io::run_scene_of(hl[i].header)) loaded.source = io::describe_scene(*own) + " (the runs' effective scene)";
      }
      bases.push_back(own->scene);
    }
  }
  ReferenceRuns out;
  for (std::size_t i = 0; i < hl.size(); ++i)
    out.runs.push_back(fit::make_reference_run(bases[i], std::move(hl[i]), measured[i], std::move(records[i])));
  out.files = std::move(hl_files);
  out.skipped = std::move(skipped);
  out.scene = std::move(loaded);
  return out;
}

}  // namespace liquefy::io
