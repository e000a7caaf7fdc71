// Scenes from TOML files (DESIGN.md section 3), validated in one place: unknown keys,
// missing keys, wrong types and out-of-range values are all collected and thrown together
// as one ConfigError, each problem naming file:line:col, the key and the allowed range.
// `--set table.key=value` overrides go through exactly the same checks.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "liquefy/dem/bed.hpp"
#include "liquefy/io/scene_keys.hpp"
#include "liquefy/physics/scene.hpp"
#include "liquefy/sinking/sink.hpp"

namespace liquefy::io {


struct LoadedScene {
  physics::Scene scene;
  sinking::SinkOptions solver;        // from the [solver] table
  std::optional<dem::DemScene> dem;   // from the [dem] table, with the medium and intruder it needs
  std::vector<std::string> warnings;  // allowed but unusual values (Gamma > 1)
  std::string source;                 // the file name, for headers and messages
  // Where drag.constant was set: "file:line:col" or the --set flag; empty: the default
  // (physics::paper_drag_constant). `sink --calibration` replaces it with the file's name.
  std::string drag_origin;
  bool drag_from_calibration = false;
  // m/s, the PGV range of the calibration's runs (`sink --calibration`); absent: none known.
  std::optional<double> drag_pgv_min, drag_pgv_max;
};

// Reads and validates a scene file; throws ConfigError (all problems) if it is not valid.
LoadedScene load_scene(const std::string& path, const std::vector<std::string>& overrides = {});

// The same from text already in memory; `source` names it in messages.
LoadedScene parse_scene(std::string_view text, const std::string& source,
                        const std::vector<std::string>& overrides = {});

}  // namespace liquefy::io
