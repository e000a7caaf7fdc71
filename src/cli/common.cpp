#include <algorithm>
#include <filesystem>
#include <iostream>
#include <thread>

#include "commands.hpp"
#include "liquefy/core/error.hpp"
#include "liquefy/core/suggest.hpp"
#include "liquefy/io/run_paths.hpp"

namespace liquefy::cli {

using io::same_file;

std::vector<ConfigProblem> output_clashes(const std::string& scene,
                                          const std::vector<std::pair<std::string, std::string>>& outputs) {
  std::vector<ConfigProblem> out;
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const auto& [flag, path] = outputs[i];
    if (path.empty()) continue;
    if (!scene.empty() && same_file(path, scene))
      out.push_back({"", flag, "= '" + path + "' is the scene file: writing it would destroy the scene"});
    for (std::size_t j = 0; j < i; ++j)
      if (!outputs[j].second.empty() && same_file(path, outputs[j].second))
        out.push_back(
            {"", flag, "= '" + path + "' is also the " + outputs[j].first + " file: give two different paths"});
  }
  return out;
}

std::vector<ConfigProblem> outputs_among_inputs(const std::vector<std::string>& inputs,
                                                const std::vector<std::pair<std::string, std::string>>& outputs) {
  std::vector<ConfigProblem> out;
  for (const auto& [flag, path] : outputs)
    for (const auto& in : inputs)
      if (!path.empty() && same_file(path, in))
        out.push_back({"", flag, "= '" + path + "' is an input run: writing it would destroy it"});
  const auto clashes = output_clashes("", outputs);
  out.insert(out.end(), clashes.begin(), clashes.end());
  return out;
}

void add_scene_args(CLI::App& cmd, SceneArgs& args) {
  cmd.add_option("scene", args.scene, "scene file (TOML, see models/)");
  cmd.add_option("--set", args.overrides,
                 "override a scene field, table.key=value (repeatable), validated like the file")
      ->take_all()
      ->allow_extra_args(false);
  cmd.add_flag("--json", args.json, "print one JSON object instead of the report");
}

void add_motion_arg(CLI::App& cmd, std::string& motion) {
  cmd.add_option("--motion", motion,
                 "a ground-motion record (AT2, CSV, two-column) replacing the scene's [shaking]; scale or cut it with "
                 "--set shaking.target_pga=G, shaking.scale, shaking.start, shaking.end, shaking.window=d5-95");
}

io::LoadedScene load(const SceneArgs& args, const std::string& motion) {
  if (args.scene.empty())
    throw ConfigError("", "scene", "is missing: give a scene file, e.g. models/lab_experiment.toml");
  io::SceneSources sources;
  sources.overrides = args.overrides;
  sources.motion = motion;
  auto loaded = io::load_scene(args.scene, sources);
  for (const auto& w : loaded.warnings) std::cerr << "liquefy: warning: " << w << "\n";
  return loaded;
}

void apply_tolerance_flag(sinking::SinkOptions& solver, const std::optional<double>& tolerance) {
  if (!tolerance) return;
  solver.tolerance = *tolerance;
  for (const auto& p : solver.problems())
    if (p.key == "tolerance") throw ConfigError("", "--tolerance", p.message);
}

io::LoadedScene load_reporting(const SceneArgs& args, std::vector<ConfigProblem> problems, const std::string& motion) {
  io::LoadedScene loaded;
  try {
    loaded = load(args, motion);
  } catch (const ConfigError& e) {
    problems.insert(problems.begin(), e.problems().begin(), e.problems().end());
    throw ConfigError(std::move(problems));
  }
  if (!problems.empty()) throw ConfigError(std::move(problems));
  return loaded;
}

std::string explain_parse_error(CLI::App& app, const CLI::ParseError& e, const std::vector<std::string>& args) {
  const auto subs = app.get_subcommands([](CLI::App*) { return true; });
  std::vector<std::string> commands;
  for (const auto* c : subs) commands.push_back(c->get_name());
  auto join = [](const std::vector<std::string>& v) {
    std::string out;
    for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
    return out;
  };
  // A mistyped command reaches CLI11 as a stray argument ("A subcommand is required").
  if (app.get_subcommands().empty()) {
    if (!args.empty() && !args.front().empty() && args.front()[0] != '-')
      return "'" + args.front() + "' is not a command: one of " + join(commands) + did_you_mean(args.front(), commands);
    return e.what();
  }
  CLI::App* cmd = app.get_subcommands().front();
  std::vector<std::string> flags;
  for (const auto* o : cmd->get_options())
    for (const auto& l : o->get_lnames()) flags.push_back("--" + l);
  std::vector<std::string> found;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.rfind("--", 0) == 0 && a.size() > 2) {
      const std::string name = a.substr(0, a.find('='));
      if (!cmd->get_option_no_throw(name))
        found.push_back("'" + name + "' is not a flag of '" + cmd->get_name() + "'" + did_you_mean(name, flags));
    }
    // `--set key value`: the value became a stray argument.
    if (a == "--set" && i + 2 < args.size() && args[i + 1].find('=') == std::string::npos &&
        args[i + 1].find('.') != std::string::npos && args[i + 2].rfind("-", 0) != 0)
      found.push_back("--set takes one argument, table.key=value: write --set " + args[i + 1] + "=" + args[i + 2]);
  }
  if (found.empty()) return e.what();
  std::string out;
  for (const auto& f : found) out += (out.empty() ? "" : "\nliquefy: error: ") + f;
  return out;
}

void warn_if_oversubscribed(const std::string& flag, int asked) {
  const unsigned cores = std::thread::hardware_concurrency();
  if (cores > 0 && asked > static_cast<int>(cores))
    std::cerr << "liquefy: warning: " << flag << " " << asked << " on a machine with " << cores
              << " cores: they share cores, which is slower, not faster\n";
}

void set_drag_provenance(sinking::SinkReport& report, const io::LoadedScene& loaded) {
  report.drag_source = loaded.drag_from_calibration ? "calibration" : loaded.drag_origin.empty() ? "default" : "scene";
  report.drag_origin = loaded.drag_origin;
}

}  // namespace liquefy::cli
