// `liquefy lesson SCENE --out lesson.html`: a self-contained page for a classroom (no network:
// its script and styles are inline) with sliders for the medium, the intruder and the shaking,
// the regime map, and h(t), chi(t) of the linear model. The page computes everything itself
// with a port of the physics (src/cli/lesson_page.html); this command only fills in the
// scene's values. tests/browser/ holds the port to `thresholds` and `sink --model linear`.
#include <cstdio>
#include <ostream>

#include "commands.hpp"
#include "lesson_page.hpp"
#include "liquefy/io/output.hpp"
#include "liquefy/physics/isostasy.hpp"
#include "liquefy_build_info.hpp"

namespace liquefy::cli {

namespace {

constexpr std::string_view scene_placeholder = "@LIQUEFY_SCENE_JSON@";

// The scene as the page's flat JSON (SI units): the sliders start here. An initial depth is
// given as its immersed volume fraction, the page's slider.
std::string scene_json(const io::LoadedScene& loaded) {
  const auto& s = loaded.scene;
  const auto& shape = s.intruder.shape;
  const auto& shaking = s.shaking;
  io::JsonObject j;
  j.add("source", loaded.source).add("version", LIQUEFY_VERSION)
      .add("saturated", s.medium.saturated).add("porosity", s.medium.porosity)
      .add("grain_density", s.medium.grain_density).add("fluid_density", s.medium.fluid_density)
      .add("friction", s.medium.friction).add("layer_thickness", s.medium.layer_thickness)
      .add("shape", std::string(physics::shape_names.name(shape.kind)))
      .add("radius", shape.radius).add("width", shape.width).add("length", shape.length).add("height", shape.height)
      .add("density", s.intruder.density)
      .add("immersed_fraction", physics::immersed_volume(shape, s.intruder.initial_depth) / physics::volume(shape))
      .add("has_shaking", shaking.has_value())
      .add("gamma", shaking ? std::optional(shaking->gamma()) : std::nullopt)
      .add("frequency", shaking ? std::optional(shaking->frequency) : std::nullopt)
      .add("duration", shaking ? shaking->duration : std::nullopt)
      .add("drag_constant", s.drag.constant).add("pgv_exponent", s.drag.pgv_exponent)
      .add("pgv_reference", s.drag.pgv_reference)
      .add("settle_tolerance", loaded.solver.settle_tolerance).add("max_time_factor", loaded.solver.max_time_factor);
  return j.str();
}

// JSON inside <script> ends at the first "</": a scene path could hold one. "<\/" is the same
// JSON string.
std::string script_safe(std::string text) {
  for (std::size_t at = text.find("</"); at != std::string::npos; at = text.find("</", at + 3)) text.insert(at + 1, "\\");
  return text;
}

}  // namespace

std::string lesson_page(const io::LoadedScene& loaded) {
  std::string page(lesson_page_template);
  const auto at = page.find(scene_placeholder);
  page.replace(at, scene_placeholder.size(), script_safe(scene_json(loaded)));
  return page;
}

void setup_lesson(CLI::App& app, LessonOptions& opts) {
  auto* cmd = app.add_subcommand(
      "lesson", "write a self-contained HTML lesson page (sliders, regime map, h(t) and chi(t)) for a scene");
  add_scene_args(*cmd, opts.scene);
  cmd->add_option("--out", opts.out_html, "the page to write (HTML, one file, opens offline)")->required();
}

int run_lesson(const LessonOptions& opts, std::ostream& out) {
  std::vector<ConfigProblem> problems = output_clashes(opts.scene.scene, {{"--out", opts.out_html}});
  const auto loaded = load_reporting(opts.scene, std::move(problems));
  const std::string page = lesson_page(loaded);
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
