// The shaking of one DEM run: the scene's [shaking] with the caller's overrides (`liquefy dem`'s
// flags, the Python module's keywords), checked in one place so both report a missing
// frequency or a negative amplitude alike. SI units.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "liquefy/analysis/run_header.hpp"
#include "liquefy/core/error.hpp"
#include "liquefy/dem/run.hpp"
#include "liquefy/io/scene_reader.hpp"

namespace liquefy::io {

struct DemShakingOverrides {
  std::optional<double> amplitude;  // m
  std::optional<double> gamma;      // 1, PGA / g: amplitude = gamma g / (2 pi f)^2
  std::optional<double> frequency;  // Hz
  std::optional<double> duration;   // s
};

// The run's shaking; a problem with it is appended to `problems` under `prefix` + the
// override's name ("--" + "frequency" for the CLI, "frequency" for Python). Under a record
// ([shaking] record, or --motion) the walls follow the record as the scene prepared it
// (windowed and scaled), baseline-corrected (motion/baseline.hpp) so that the walls return
// near their start instead of drifting; its duration is the default, and amplitude, gamma
// and frequency do not apply (scale a record with shaking.scale or shaking.target_pga).
dem::ShakeSpec dem_shaking(const LoadedScene& loaded, const DemShakingOverrides& overrides, const std::string& prefix,
                           std::vector<ConfigProblem>& problems);

// The walls' record for a prepared motion: its baseline-corrected a, v and d, and the FNV-1a
// hash of its samples (dt, t0 and a, as doubles).
dem::WallRecord wall_record(const motion::GroundMotion& prepared);

// What the run's header says of the record that drove it (analysis/run_header.hpp): the file,
// the samples' hash, the cut and the scale, and the intensity measures of the prepared motion.
analysis::RunMotion run_motion(const SceneRecord& record);

// The record that drove a run, rebuilt from its header (`# motion_file:`, `# motion:`) for
// the fit: the file read again (its path as the run named it, relative to where the run was
// made), cut as the header says (d5-95, or a start-end window that began at the file's first
// sample) and scaled by the header's factor. It must match the header: the same sample count
// and dt, and the same hash or, when the factor's 9 printed digits round the samples, PGA and
// PGV within 1e-6. A ConfigError names the header line and what differs.
motion::GroundMotion run_record(const analysis::RunHeader& header);

}  // namespace liquefy::io
