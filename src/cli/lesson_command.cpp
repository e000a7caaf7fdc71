// `liquefy lesson SCENE --out lesson.html`: a self-contained page for a classroom (no network:
// its script and styles are inline) with sliders for the medium, the intruder and the shaking,
// the regime map, and h(t), chi(t) of the linear model. The page computes everything itself
// with a port of the physics (src/cli/lesson_page.html); this command only fills in the
// scene's values (and, with --dem, a DEM run's chi(t) to draw beside the model's).
// tests/browser/ holds the port to `thresholds` and `sink --model linear`.
#include <algorithm>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "lesson_page.hpp"
#include "liquefy/io/output.hpp"
#include "liquefy/io/trajectory_reader.hpp"
#include "liquefy/physics/shape.hpp"
#include "liquefy_build_info.hpp"

namespace liquefy::cli {

namespace {

struct DemRunForLesson {
  analysis::Trajectory run;
  std::string path;
};

constexpr std::string_view scene_placeholder = "@LIQUEFY_SCENE_JSON@";
constexpr std::string_view dem_placeholder = "@LIQUEFY_DEM_JSON@";
// A DEM run's rows drawn on the page, at most: a 10 s run at 5 ms is 2000 rows, and the chart
// is some 400 px wide, so every k-th row keeps the page small (about 25 bytes a point).
constexpr std::size_t max_dem_points = 1000;

// The scene as the page's flat JSON (SI units): the sliders start here. An initial depth is
// given as its immersed volume fraction, the page's slider.
std::string scene_json(const io::LoadedScene& loaded) {
  const auto& s = loaded.scene;
  const auto& shape = s.intruder.shape;
  const auto& shaking = s.shaking;
  io::JsonObject j;
  j.add("source", loaded.source)
      .add("version", LIQUEFY_VERSION)
      .add("saturated", s.medium.saturated)
      .add("porosity", s.medium.porosity)
      .add("grain_density", s.medium.grain_density)
      .add("fluid_density", s.medium.fluid_density)
      .add("friction", s.medium.friction)
      .add("layer_thickness", s.medium.layer_thickness)
      .add("shape", std::string(physics::shape_names.name(shape.kind)))
      .add("radius", shape.radius)
      .add("width", shape.width)
      .add("length", shape.length)
      .add("height", shape.height)
      .add("density", s.intruder.density)
      .add("immersed_fraction", physics::immersed_volume(shape, s.intruder.initial_depth) / physics::volume(shape))
      .add("has_shaking", shaking.has_value())
      .add("gamma", shaking ? std::optional(shaking->gamma()) : std::nullopt)
      .add("frequency", shaking ? std::optional(shaking->frequency) : std::nullopt)
      .add("duration", shaking ? shaking->duration : std::nullopt)
      .add("drag_constant", s.drag.constant)
      .add("pgv_exponent", s.drag.pgv_exponent)
      .add("pgv_reference", s.drag.pgv_reference)
      .add("settle_tolerance", loaded.solver.settle_tolerance)
      .add("max_time_factor", loaded.solver.max_time_factor);
  return j.str();
}

// JSON inside <script> ends at the first "</": a scene path could hold one. "<\/" is the same
// JSON string.
std::string script_safe(std::string text) {
  for (std::size_t at = text.find("</"); at != std::string::npos; at = text.find("</", at + 3))
    text.insert(at + 1, "\\");
  return text;
}

// A DEM run as the page's JSON: its t (s) and chi (1) every k-th row (the last row kept), and
// the conditions its header gives.
std::string dem_json(const analysis::Trajectory& run, const std::string& path) {
  const std::size_t n = run.t.size(), stride = std::max<std::size_t>(1, (n + max_dem_points - 1) / max_dem_points);
  std::vector<std::optional<double>> t, chi;
  for (std::size_t i = 0; i < n; i += stride) t.emplace_back(run.t[i]), chi.emplace_back(run.chi[i]);
  if (n > 0 && (n - 1) % stride != 0) t.emplace_back(run.t.back()), chi.emplace_back(run.chi.back());
  auto meta = [&](const std::string& key) {
    const auto it = run.meta.find(key);
    return it == run.meta.end() ? std::string() : it->second;
  };
  io::JsonObject j;
  j.add("source", path)
      .add("rows", static_cast<long>(n))
      .add("gamma", meta("shaking.gamma"))
      .add("frequency", meta("shaking.frequency_Hz"))
      .add("saturated", meta("bed.saturated"))
      .add("t", t)
      .add("chi", chi);
  return j.str();
}

void fill(std::string& page, std::string_view placeholder, const std::string& json) {
  const auto at = page.find(placeholder);
  page.replace(at, placeholder.size(), script_safe(json));
}

// lesson_page.html with the scene's values (and a DEM run) filled in.
std::string lesson_page(const io::LoadedScene& loaded, const std::optional<DemRunForLesson>& dem) {
  std::string page(lesson_page_template);
  fill(page, scene_placeholder, scene_json(loaded));
  fill(page, dem_placeholder, dem ? dem_json(dem->run, dem->path) : "null");
  return page;
}

}  // namespace

void setup_lesson(CLI::App& app, LessonOptions& opts) {
  auto* cmd = app.add_subcommand(
      "lesson", "write a self-contained HTML lesson page (sliders, regime map, h(t) and chi(t)) for a scene");
  add_scene_args(*cmd, opts.scene);
  cmd->add_option("--out", opts.out_html, "the page to write (HTML, one file, opens offline)")->required();
  cmd->add_option("--dem", opts.dem_csv,
                  "a DEM run's trajectory CSV (liquefy dem --out): its chi(t) drawn beside the model's");
}

int run_lesson(const LessonOptions& opts, std::ostream& out) {
  std::vector<ConfigProblem> problems = output_clashes(opts.scene.scene, {{"--out", opts.out_html}});
  if (!opts.dem_csv.empty())
    for (auto& p : outputs_among_inputs({opts.dem_csv}, {{"--out", opts.out_html}})) problems.push_back(std::move(p));
  const auto loaded = load_reporting(opts.scene, std::move(problems));
  std::optional<DemRunForLesson> dem;
  if (!opts.dem_csv.empty()) dem = DemRunForLesson{io::read_trajectory_csv(opts.dem_csv), opts.dem_csv};
  const std::string page = lesson_page(loaded, dem);
  io::write_atomically(opts.out_html, [&](std::ostream& os) { os << page; });
  if (opts.scene.json) {
    io::JsonObject j;
    j.add("scene", loaded.source).add("out", opts.out_html).add("bytes", static_cast<long>(page.size()));
    out << j.str() << "\n";
    return 0;
  }
  out << "lesson       " << opts.out_html << " (" << page.size() / 1024 + 1 << " kB, scene " << loaded.source
      << "): open it in a web browser; it needs no network\n";
  return 0;
}

}  // namespace liquefy::cli
