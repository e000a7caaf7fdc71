#include "liquefy/physics/drag.hpp"

#include <array>

namespace liquefy::physics {

std::span<const DragLawInfo> drag_laws() {
  static constexpr std::array<DragLawInfo, 1> laws{{
      {"pgv", "t_half = (C / PGV) (PGV / pgv_reference)^(1 - n) (paper eq. tdemi2: n = 1, t_half = C / PGV), alpha from eq. t12lettre"},
  }};
  return laws;
}

}  // namespace liquefy::physics
