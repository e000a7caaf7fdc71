// What the sinking physics tests share: a bundled scene by name (with --set overrides) and a
// plain schedule (start depth, end time, output interval; no events).
#pragma once

#include <string>
#include <vector>

#include "liquefy/io/scene_reader.hpp"
#include "liquefy/sinking/integrator.hpp"

namespace liquefy::test {

inline io::LoadedScene scene(const char* name, const std::vector<std::string>& sets = {}) {
  return io::load_scene(std::string(LIQUEFY_SOURCE_DIR "/models/") + name, sets);
}

inline sinking::Schedule span(double h0, double t_end, double dt) {
  sinking::Schedule s;
  s.h0 = h0;
  s.t_end = t_end;
  s.output_interval = dt;
  return s;
}

}  // namespace liquefy::test
