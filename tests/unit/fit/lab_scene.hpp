// The lab scene the fit's unit tests make synthetic runs in (DESIGN.md: 40 mm sphere,
// rho_B = 1030, on rho_s = 1050 grains): inertia matters there (m/alpha ~ 5 % of t_half), so
// the three sinking models differ.
#pragma once

#include <optional>

#include "liquefy/physics/scene.hpp"

namespace liquefy::test {

inline physics::Scene lab_base() {
  physics::Scene s;
  s.medium = {1050.0, 1000.0, 0.355, 0.48, true, std::nullopt};
  s.intruder.shape = physics::Shape::sphere(0.02);
  s.intruder.density = 1030.0;
  return s;
}

}  // namespace liquefy::test
