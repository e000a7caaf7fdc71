// Kanai-Tajimi filtered white noise under a Saragoni-Hart envelope (equations in the header).
#include "liquefy/motion/synthetic.hpp"

#include <cmath>
#include <random>

#include "liquefy/core/error.hpp"
#include "liquefy/core/units.hpp"
#include "liquefy/motion/baseline.hpp"

namespace liquefy::motion {

Problems SynthOptions::problems() const {
  Problems p;
  if (!(pga_g > 0.0 && pga_g <= 10.0)) p.push_back({"", "pga", "= " + fmt(pga_g) + " violates 0 < pga <= 10 (g)"});
  if (!(duration >= 1.0 && duration <= 600.0))
    p.push_back({"", "duration", "= " + fmt(duration) + " violates 1 <= duration <= 600 (s)"});
  if (!(dt > 0.0 && dt <= 0.05))
    p.push_back({"", "dt", "= " + fmt(dt) + " violates 0 < dt <= 0.05 (s)"});
  else if (std::isfinite(duration) && dt > duration / 100.0)
    p.push_back({"", "dt", "= " + fmt(dt) + " violates dt <= duration / 100 = " + fmt(duration / 100.0) + " (s)"});
  if (dt > 0.0 && std::isfinite(dt) && !(f0 >= 0.1 && f0 <= 0.2 / dt))
    p.push_back({"", "f0",
                 "= " + fmt(f0) + " violates 0.1 <= f0 <= 0.2 / dt = " + fmt(0.2 / dt) +
                     " (Hz; well below the Nyquist frequency)"});
  if (!(zeta > 0.0 && zeta <= 1.5)) p.push_back({"", "zeta", "= " + fmt(zeta) + " violates 0 < zeta <= 1.5"});
  return p;
}

double kanai_tajimi_peak(double zeta) { return std::sqrt(std::sqrt(1.0 + 8.0 * zeta * zeta) - 1.0) / (2.0 * zeta); }

namespace {

// Standard normal deviates from a fully specified generator (Box-Muller on 53-bit uniforms).
class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : gen_(seed) {}
  double operator()() {
    if (has_spare_) return has_spare_ = false, spare_;
    const double u1 = (static_cast<double>(gen_() >> 11) + 1.0) * 0x1.0p-53;  // (0, 1]
    const double u2 = static_cast<double>(gen_() >> 11) * 0x1.0p-53;          // [0, 1)
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * pi * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * pi * u2);
  }

 private:
  std::mt19937_64 gen_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace

SyntheticMotion synthesize(const SynthOptions& o) {
  if (auto p = o.problems(); !p.empty()) throw ConfigError(prefixed(std::move(p), "--"));
  const auto n = static_cast<std::size_t>(std::floor(o.duration / o.dt + 1e-9)) + 1;
  Gaussian gauss(o.seed);
  std::vector<double> w(n);
  for (double& x : w) x = gauss() / std::sqrt(o.dt);  // unit two-sided spectral density; the PGA scaling sets the level

  // The soil filter and the high-pass: y = (x, x', x_f, x_f'), RK4 with the noise linear
  // between samples; the output is x_f'' = a_KT - 2 zeta_f w_f x_f' - w_f^2 x_f.
  const double wg = 2.0 * pi * o.f0, z = o.zeta, wf = clough_penzien_ratio * wg, zf = std::sqrt(0.5);
  auto a_kt = [&](const double* y) { return -(2.0 * z * wg * y[1] + wg * wg * y[0]); };
  auto deriv = [&](const double* y, double input, double* dy) {
    dy[0] = y[1];
    dy[1] = -input - 2.0 * z * wg * y[1] - wg * wg * y[0];
    dy[2] = y[3];
    dy[3] = a_kt(y) - 2.0 * zf * wf * y[3] - wf * wf * y[2];
  };
  constexpr int sub = 4;
  const double h = o.dt / sub;
  GroundMotion m;
  m.dt = o.dt;
  m.a.assign(n, 0.0);
  double y[4] = {0.0, 0.0, 0.0, 0.0};
  for (std::size_t i = 0; i + 1 < n; ++i) {
    for (int s = 0; s < sub; ++s) {
      auto in = [&](double f) { return w[i] + f * (w[i + 1] - w[i]); };
      const double f0 = static_cast<double>(s) / sub, f1 = (s + 0.5) / sub, f2 = (s + 1.0) / sub;
      double k1[4], k2[4], k3[4], k4[4], t[4];
      deriv(y, in(f0), k1);
      for (int j = 0; j < 4; ++j) t[j] = y[j] + 0.5 * h * k1[j];
      deriv(t, in(f1), k2);
      for (int j = 0; j < 4; ++j) t[j] = y[j] + 0.5 * h * k2[j];
      deriv(t, in(f1), k3);
      for (int j = 0; j < 4; ++j) t[j] = y[j] + h * k3[j];
      deriv(t, in(f2), k4);
      for (int j = 0; j < 4; ++j) y[j] += h / 6.0 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
    }
    m.a[i + 1] = a_kt(y) - 2.0 * zf * wf * y[3] - wf * wf * y[2];
  }
  // The Saragoni-Hart envelope, peak 1 at t_p = eps T_w, eta at T_w.
  const double eps = saragoni_hart_eps, eta = saragoni_hart_eta;
  const double b = -eps * std::log(eta) / (1.0 + eps * (std::log(eps) - 1.0));
  const double tp = eps * o.duration;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = m.time(i);
    m.a[i] *= t <= 0.0 ? 0.0 : std::pow(t / tp, b) * std::exp(b * (1.0 - t / tp));
  }
  const auto corrected = baseline_correct(m);
  SyntheticMotion out;
  out.motion = scaled_to_pga(corrected.motion, o.pga_g);
  out.header = {
      "liquefy synthetic ground motion (not a recorded earthquake): Kanai-Tajimi filtered white noise (Clough-Penzien high-pass at f0 / 10) under a "
      "Saragoni-Hart envelope, baseline corrected (linear in velocity), scaled to the PGA",
      "pga = " + fmt(o.pga_g) + " g, duration = " + fmt(o.duration) + " s, seed = " + std::to_string(o.seed) +
          ", f0 = " + fmt(o.f0) + " Hz, zeta = " + fmt(o.zeta) + ", dt = " + fmt(o.dt) +
          " s, high-pass f_f = " + fmt(clough_penzien_ratio * o.f0) +
          " Hz; envelope (t/tp)^b exp(b(1 - t/tp)), tp = " + fmt(eps) + " T_w, b = " + fmt(b, 6) +
          " (e(T_w) = " + fmt(eta) + "); RK4 filter, mt19937_64 + Box-Muller; liquefy motion synth"};
  return out;
}

}  // namespace liquefy::motion
