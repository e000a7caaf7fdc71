#include <iostream>

#include "commands.hpp"
#include "liquefy/core/error.hpp"

namespace liquefy::cli {

void add_scene_args(CLI::App& cmd, SceneArgs& args) {
  cmd.add_option("scene", args.scene, "scene file (TOML, see models/)");
  cmd.add_option("--set", args.overrides,
                 "override a scene field, table.key=value (repeatable), validated like the file")
      ->take_all()
      ->allow_extra_args(false);
  cmd.add_flag("--json", args.json, "print one JSON object instead of the report");
}

io::LoadedScene load(const SceneArgs& args) {
  if (args.scene.empty()) throw ConfigError("", "scene", "is missing: give a scene file, e.g. models/lab_experiment.toml");
  auto loaded = io::load_scene(args.scene, args.overrides);
  for (const auto& w : loaded.warnings) std::cerr << "liquefy: warning: " << w << "\n";
  return loaded;
}

}  // namespace liquefy::cli
