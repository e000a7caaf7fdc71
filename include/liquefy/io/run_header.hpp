// The run header of a DEM trajectory CSV (DESIGN.md section 3), written and read here only:
// `liquefy dem` and `liquefy sweep` write it, the trajectory reader reads it for `analyze`,
// `phase` and `fit`. One reader with one set of messages (file:line, the key, its range);
// files written before a key existed still read (the key is then absent).
//
// The effective scene: since provenance was added, each run carries the scene it was made
// with (every table the DEM reads, after --set and the sweep's per-run shaking, medium and
// seed) as `# | ` TOML lines under `# effective_scene: fnv1a64 = 0x..., lines = N`. Consumers
// build the run's scene from it and never need the scene file; a block whose hash does not
// match (edited after the run) is refused at its header line.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "liquefy/analysis/trajectory.hpp"
#include "liquefy/dem/run.hpp"
#include "liquefy/io/scene_reader.hpp"

namespace liquefy::io {

// The header's lines, without the leading "# ", in the order the reader expects them
// (absent fields are not written). The program line and the units line are the CSV's.
std::vector<std::string> run_header_lines(const analysis::RunHeader& header);

// The typed header of a trajectory from its metadata (`meta`, `meta_line`) and the effective
// scene's `# | ` lines (line number, text after "| "). Every present key is checked for its
// type and range; every problem at once, as one ConfigError naming file:line, key and range.
analysis::RunHeader parse_run_header(const analysis::Trajectory& t,
                                     const std::vector<std::pair<int, std::string>>& scene_block = {});

// The scene a DEM run used as TOML: [medium] (its porosity the bed's measured one, which is
// what the run had), [intruder] (a disc resting where the bed holds it: its h0 is the
// header's), [shaking] (the run's) and [dem] with every field, the defaults made explicit.
std::string effective_scene_toml(const dem::DemScene& scene, const dem::ShakeSpec& shake, double porosity);
// The block for a run header: the TOML (lines without trailing blanks) and its hash.
analysis::EffectiveScene make_effective_scene(const std::string& toml);

// FNV-1a, 64 bits, of `text` (core/hash.hpp): the block's hash.
std::uint64_t fnv1a64(std::string_view text);

// The run's scene from its effective-scene block; nothing for a run written before the block.
// Throws ConfigError (naming the file and the block's lines) if the block is not a valid scene.
std::optional<LoadedScene> run_scene_of(const analysis::RunHeader& header);

// A scene in a few words for titles and reports: "2D DEM, 150 grains, 5 cm box" (", dry" for a
// dry bed); a scene without a [dem] table: its source.
std::string describe_scene(const LoadedScene& scene);

}  // namespace liquefy::io
