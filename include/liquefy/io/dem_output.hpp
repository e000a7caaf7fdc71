// Files of DEM runs: the intruder's trajectory CSV (DESIGN.md section 3), ParaView-readable
// legacy VTK frames of the grains and walls, packed-bed caches and run checkpoints. Every
// file is written to a temporary and renamed into place.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "liquefy/dem/run.hpp"

namespace liquefy::io {

// Columns t_s,x_m,y_m,h_m,chi,vx_m_s,vy_m_s,ax_m_s2,ay_m_s2,box_x_m,h_level_m (h_m below the
// bed surface beside the intruder, h_level_m below the fixed water level; files written before
// h_level_m existed have h_m from the water level); `header` lines are written after '# '
// before the units line.
void write_dem_csv(const std::string& path, const std::vector<dem::DemRow>& rows,
                   const std::vector<std::string>& header);

// grains_NNNNN.vtk (points with radius, velocity, omega, contact count) and walls_NNNNN.vtk
// (the floor and the two lateral walls at their current position) in `dir`.
void write_vtk_frame(const std::string& dir, int index, const dem::Engine& engine, double wall_height);

// The bed cache: `dir`/bed-<key>.bin. load returns nothing when absent or unreadable.
std::string bed_cache_path(const std::string& dir, const dem::DemScene& scene);
std::optional<dem::Bed> load_cached_bed(const std::string& path);
void save_cached_bed(const std::string& path, const dem::Bed& bed);

// Checkpoints of a run in progress.
void save_checkpoint(const std::string& path, const dem::DemRun& run);
// The run saved at `path`, or nothing if there is no file; throws IoError if it is not
// a checkpoint of this scene and shaking.
std::optional<dem::DemRun> load_checkpoint(const std::string& path, const dem::DemScene& scene,
                                           const dem::ShakeSpec& shake, int threads);

// The default cache directory: $LIQUEFY_CACHE, else $XDG_CACHE_HOME/liquefy, else ~/.cache/liquefy.
std::string default_cache_dir();

}  // namespace liquefy::io
