// A measured trajectory of the intruder (a DEM run, an experiment, or a `sink` output), as
// the analysis and the fitter see it: the columns they use and the header's metadata. Pure
// data; reading and writing files is io's job (io/trajectory_reader.hpp).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "liquefy/analysis/run_header.hpp"

namespace liquefy::analysis {

struct Trajectory {
  std::string source;  // the file it was read from (for messages)
  // Header metadata: "section.key" -> text, from `# section: key = value, key = value` lines
  // (`# scene: path` gives "scene"). DEM runs carry e.g. "shaking.pgv_m_s", "shaking.gamma",
  // "shaking.frequency_Hz", "bed.porosity", "bed.saturated", "intruder.h0_m", "intruder.h_iso_m".
  std::map<std::string, std::string> meta;
  std::map<std::string, int> meta_line;  // the header line each meta entry came from (messages)
  // The same header typed and checked (io's reader fills it from meta; in-memory trajectories
  // set it directly). Analysis and fit read the run's conditions from here, never from meta.
  RunHeader header;
  std::vector<double> t;    // s, strictly increasing
  std::vector<double> h;    // m, immersed depth of the intruder's lowest point (downward)
  std::vector<double> chi;  // 1, normalized emerged volume
  std::vector<double> ay;   // m/s^2, vertical acceleration; empty when the file has none
};

}  // namespace liquefy::analysis
