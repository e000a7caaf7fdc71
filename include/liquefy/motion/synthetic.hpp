// Synthetic ground motions: Kanai-Tajimi filtered white noise under a Saragoni-Hart envelope,
// baseline corrected and scaled to a PGA. Deterministic for a seed (a specified generator,
// std::mt19937_64, and our own Box-Muller: std::normal_distribution differs between
// standard libraries). A stationary Gaussian white noise w(t) drives the Kanai-Tajimi soil
// filter (Kanai 1957, Tajimi 1960), a damped oscillator of ground frequency w_g = 2 pi f0
// and damping zeta_g:
//   x'' + 2 zeta_g w_g x' + w_g^2 x = -w(t),   a_f(t) = -(2 zeta_g w_g x' + w_g^2 x),
// whose power spectrum is |H|^2 = (1 + 4 zeta_g^2 r^2) / ((1 - r^2)^2 + 4 zeta_g^2 r^2),
// r = f / f0, peaking at r_p = sqrt(sqrt(1 + 8 zeta_g^2) - 1) / (2 zeta_g) (kanai_tajimi_peak).
// Kanai-Tajimi passes the noise's lowest frequencies unattenuated (|H| -> 1 as f -> 0), which
// would dominate the velocity (a PGV of about 1 m/s at 0.3 g, three times a typical record's)
// and the displacement; the usual remedy, the Clough-Penzien (1975) high-pass, follows it:
//   x_f'' + 2 zeta_f w_f x_f' + w_f^2 x_f = a_f,   a(t) = x_f'',  w_f = w_g / 10,
// with zeta_f = 1/sqrt(2) (no resonance of its own: |H_f|^2 = r_f^4 / (1 + r_f^4), r_f = f / f_f,
// within 0.2 % of 1 from f0 / 2 up), so the spectral peak stays the Kanai-Tajimi one.
// The filtered noise is modulated by the Saragoni-Hart (1974) envelope in Boore's (2003)
// normalization, e(t) = (t / t_p)^b exp(b (1 - t / t_p)), t_p = eps T_w, with e(T_w) = eta:
//   b = -eps ln(eta) / (1 + eps (ln(eps) - 1)),  eps = 0.2, eta = 0.05, T_w the duration;
// then baseline-corrected (baseline.hpp: the linear-in-velocity correction, so v and d end
// near rest) and scaled to the PGA. The oscillator is integrated by classical Runge-Kutta,
// 4 sub-steps per sample, the noise linear between samples. SI units, PGA in g.
#pragma once

#include "liquefy/core/error.hpp"

#include <cstdint>
#include <string>
#include <vector>

#include "liquefy/motion/ground_motion.hpp"

namespace liquefy::motion {

struct SynthOptions {
  double pga_g = 0.3;      // g, the PGA it is scaled to: (0, 10]
  double duration = 20.0;  // s, T_w: [1, 600]
  std::uint64_t seed = 1;  // the generator's seed
  double f0 = 2.5;         // Hz, the soil filter's frequency: [0.1, 0.2 / dt]
  double zeta = 0.6;       // 1, its damping: (0, 1.5]
  double dt = 0.005;       // s, the sample interval: (0, 0.05], at most duration / 100

  // Problems, one string each, "name = value violates range".
  [[nodiscard]] Problems problems() const;
};

inline constexpr double saragoni_hart_eps = 0.2, saragoni_hart_eta = 0.05;
inline constexpr double clough_penzien_ratio = 0.1;  // w_f / w_g

// r_p = f_peak / f0 of the Kanai-Tajimi power spectrum for damping zeta.
double kanai_tajimi_peak(double zeta);

struct SyntheticMotion {
  GroundMotion motion;              // m/s^2, from t = 0, PGA = pga_g g
  std::vector<std::string> header;  // two lines: the method, and its parameters and seed
};
// Throws ConfigError (all problems) for bad options.
SyntheticMotion synthesize(const SynthOptions& o);

}  // namespace liquefy::motion
