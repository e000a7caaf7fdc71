#include "liquefy/physics/drag.hpp"

#include <array>

#include "liquefy/core/units.hpp"

namespace liquefy::physics {

std::span<const DragLawInfo> drag_laws() {
  static constexpr std::array<DragLawInfo, 1> laws{{
      {"pgv",
       "t_half = (C / PGV) (PGV / pgv_reference)^(1 - n) (paper eq. tdemi2: n = 1, t_half = C / PGV), alpha from eq. t12lettre"},
  }};
  return laws;
}

std::optional<std::string> drag_scale_note(const DragLaw& d, const Shape& s) {
  if (d.constant != paper_drag_constant) return std::nullopt;
  const double size = intruder_size(s);
  if (size >= paper_intruder_size_lo && size <= paper_intruder_size_hi) return std::nullopt;
  return "C = " + fmt(paper_drag_constant) +
         " m is the paper's, calibrated on intruders 24-40 mm across over mm grains; "
         "this intruder is " +
         fmt(size, 4) + " m across, outside " + fmt(paper_intruder_size_lo) + " .. " + fmt(paper_intruder_size_hi) +
         " m (a factor 10 around them): the sinking times and settlement are an "
         "extrapolation in scale, calibrate C (liquefy fit) or give drag.constant and drag.constant_se";
}

}  // namespace liquefy::physics
