// A scene: the medium, the intruder (the building), the shaking and the drag law. Pure
// data; io/scene_reader builds and validates it from a TOML file.
#pragma once

#include <optional>

#include "liquefy/physics/drag.hpp"
#include "liquefy/physics/medium.hpp"
#include "liquefy/physics/shape.hpp"

namespace liquefy::physics {

struct Intruder {
  Shape shape;
  double density = 1030.0;     // kg/m^3, rho_B (bulk density of the building)
  double initial_depth = 0.0;  // m, h0: immersed depth at rest before shaking
};

struct Scene {
  Medium medium;
  Intruder intruder;
  std::optional<Shaking> shaking;  // absent: thresholds only
  DragLaw drag;
};

}  // namespace liquefy::physics
