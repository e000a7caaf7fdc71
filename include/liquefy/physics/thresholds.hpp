// The analytic regime boundaries of the paper (eqs. pipj, pbpk, threshold, thresholddry)
// and the regime a given Gamma = PGA/g falls in: rigid, heterogeneous liquefaction (H.L.)
// or global excitation liquefaction (G.E.L.).
#pragma once

#include <string_view>

#include "liquefy/core/names.hpp"
#include "liquefy/physics/medium.hpp"
#include "liquefy/physics/shape.hpp"

namespace liquefy::physics {

enum class Regime { rigid, hl, gel };
inline constexpr auto regime_names =
    make_names(std::pair{Regime::rigid, "rigid"}, std::pair{Regime::hl, "hl"}, std::pair{Regime::gel, "gel"});

struct Thresholds {
  double rho_eff = 0.0;             // kg/m^3, effective density of the medium
  double gamma_hl = 0.0;            // 1, rigid / H.L.: mu (rho_s - rho_w) / rho_s; dry: mu
  double gamma_gel = 0.0;           // 1, H.L. / G.E.L. for an emerged intruder: mu
  double gamma_gel_immersed = 0.0;  // 1, H.L. / G.E.L. for the initial immersion (Gamma_GEL,1)
};

// Thresholds for an intruder of density rho_b (kg/m^3) resting at immersed depth h0 (m).
Thresholds compute_thresholds(const Medium& medium, const Shape& shape, double rho_b, double h0);

// Rigid below gamma_hl, H.L. up to gamma_gel_immersed, G.E.L. above. When
// gamma_gel_immersed <= gamma_hl (dry media, deeply immersed light intruders) there is no
// H.L. band: the medium goes straight from rigid to G.E.L. Throws NumericalError when gamma or
// a threshold is NaN (never a regime for NaN).
Regime classify(double gamma, const Thresholds& t);

// The boundary nearest to gamma and the signed distance to it (gamma - boundary).
struct RegimeMargin {
  Regime regime = Regime::rigid;
  std::string_view nearest;  // "Gamma_HL" or "Gamma_GEL_im"
  double boundary = 0.0;     // 1
  double margin = 0.0;       // 1, gamma - boundary
};
RegimeMargin regime_margin(double gamma, const Thresholds& t);

// What the thresholds mean for a saturated scene, and what they do not cover: printed with
// every saturated result, since an engineer used to CSR/CRR triggering reads "rigid,
// settlement 0" as "safe". One text, so the CLI, the Python module and the README agree.
inline constexpr std::string_view drained_scope =
    "drained model: Gamma_HL is where shaking overcomes the grains' friction while the pore water drains freely; "
    "it does not cover pore-pressure build-up in loose sand (undrained, cyclic triggering as in CSR/CRR methods), "
    "so 'rigid' means no drained fluidization, not 'safe'";

}  // namespace liquefy::physics
