#include "liquefy/physics/thresholds.hpp"

#include <cmath>

#include "liquefy/core/error.hpp"

namespace liquefy::physics {

Thresholds compute_thresholds(const Medium& m, const Shape& shape, double rho_b, double h0) {
  Thresholds t;
  t.rho_eff = effective_density(m);
  t.gamma_gel = m.friction;  // eq. pbpk: the emerged intruder slides on the grain below it
  if (m.saturated) {
    // eq. pipj: buoyancy carries part of each grain's weight, so grains slide earlier.
    t.gamma_hl = m.friction * (m.grain_density - m.fluid_density) / m.grain_density;
    // The immersed part of the intruder is buoyed too, which lowers its sliding threshold.
    const double immersed = immersed_volume(shape, h0) / volume(shape);
    t.gamma_gel_immersed = m.friction * (1.0 - immersed * m.fluid_density / rho_b);
  } else {
    // eq. thresholddry: without water grains and intruder slide together, at mu.
    t.gamma_hl = m.friction;
    t.gamma_gel_immersed = m.friction;
  }
  return t;
}

Regime classify(double gamma, const Thresholds& t) {
  // NaN compares false with everything and would fall through to G.E.L.: a regime must come
  // from numbers. The scene reader bounds every input, so reaching this is a bug upstream.
  if (std::isnan(gamma) || std::isnan(t.gamma_hl) || std::isnan(t.gamma_gel_immersed))
    throw NumericalError("physics::classify", "classify", "NaN",
                         "Gamma = " + fmt(gamma) + ", Gamma_HL = " + fmt(t.gamma_hl) +
                             ", Gamma_GEL_im = " + fmt(t.gamma_gel_immersed) + ": no regime for NaN");
  if (gamma < t.gamma_hl) return Regime::rigid;
  if (gamma < t.gamma_gel_immersed) return Regime::hl;
  return Regime::gel;
}

RegimeMargin regime_margin(double gamma, const Thresholds& t) {
  RegimeMargin r;
  r.regime = classify(gamma, t);
  const double d_hl = gamma - t.gamma_hl;
  const double d_gel = gamma - t.gamma_gel_immersed;
  // Without an H.L. band only the lower boundary separates rigid from G.E.L.
  const bool use_hl = t.gamma_gel_immersed <= t.gamma_hl || std::abs(d_hl) <= std::abs(d_gel);
  r.nearest = use_hl ? "Gamma_HL" : "Gamma_GEL_im";
  r.boundary = use_hl ? t.gamma_hl : t.gamma_gel_immersed;
  r.margin = use_hl ? d_hl : d_gel;
  return r;
}

}  // namespace liquefy::physics
