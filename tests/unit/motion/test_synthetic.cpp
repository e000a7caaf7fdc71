// Synthetic records (motion/synthetic.hpp): deterministic for a seed, and the bundled ones in
// models/motions/kt_*.AT2 are what their headers say: read back, each has the PGA and
// duration it was made with, is regenerated sample for sample from its header's parameters,
// and its spectrum peaks near the Kanai-Tajimi peak r_p f0.
//
// The spectral peak: the periodogram of one realization scatters by 100 % per frequency bin
// (an exponential variable), so it is smoothed by a moving average over +-f0/4 (some 7 to 40
// bins at these durations' df = 1/T_pad) before its maximum is taken over [f0/4, 3 f0]. Over
// 20 seeds at each bundled setting the smoothed peak lay within 0.80 - 1.20 of r_p f0
// (SmoothedPeakOverSeeds prints them); the envelope's modulation and the finite record
// broaden the Kanai-Tajimi peak, which falls by about 30 % at +-25 % of r_p for zeta = 0.3 - 0.4.
// The tolerance, +-30 %, is wider than that scatter and still rejects the filter's frequency
// being wrong by a factor 1.5 (or the high-pass's corner, f0/10, being taken for the peak).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <regex>

#include "liquefy/core/error.hpp"
#include "liquefy/core/units.hpp"
#include "liquefy/io/motion_reader.hpp"
#include "liquefy/motion/intensity.hpp"
#include "liquefy/motion/synthetic.hpp"

namespace {

using namespace liquefy;

double smoothed_peak(const motion::GroundMotion& m, double f0) {
  const auto s = motion::fourier_amplitudes(m);
  const auto half = static_cast<std::size_t>(std::ceil(0.5 * f0 / s.df));
  double best = -1.0, at = 0.0;
  for (std::size_t k = static_cast<std::size_t>(0.25 * f0 / s.df);
       k * s.df <= 3.0 * f0 && k + half < s.amplitude.size(); ++k) {
    double sum = 0.0;
    for (std::size_t j = k - std::min(k, half); j <= k + half; ++j) sum += s.amplitude[j] * s.amplitude[j];
    if (sum > best) best = sum, at = static_cast<double>(k) * s.df;
  }
  return at;
}

double header_number(const std::string& line, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(line, m, std::regex(key + " = ([0-9.eE+-]+)"))) return -1.0;
  return std::stod(m[1]);
}

}  // namespace

TEST(Synthetic, IsDeterministicForASeedAndDiffersBetweenSeeds) {
  motion::SynthOptions o;
  o.duration = 10.0;
  const auto a = motion::synthesize(o), b = motion::synthesize(o);
  EXPECT_EQ(a.motion.a, b.motion.a);
  o.seed = 2;
  const auto c = motion::synthesize(o);
  EXPECT_NE(a.motion.a, c.motion.a);
  double pga = 0.0;
  for (double x : c.motion.a) pga = std::max(pga, std::abs(x));
  EXPECT_NEAR(pga, 0.3 * standard_gravity, 1e-12);
  EXPECT_EQ(a.motion.size(), 2001u);
}

TEST(Synthetic, BadOptionsAreRefusedWithTheirRanges) {
  motion::SynthOptions o;
  o.pga_g = 0.0;
  o.f0 = 100.0;
  try {
    motion::synthesize(o);
    FAIL();
  } catch (const ConfigError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("--pga = 0 violates 0 < pga <= 10 (g)"), std::string::npos) << w;
    EXPECT_NE(w.find("--f0 = 100 violates 0.1 <= f0 <= 0.2 / dt = 40"), std::string::npos) << w;
  }
}

TEST(Synthetic, SmoothedPeakOverSeeds) {
  // The scatter the tolerance above is set from (printed, and bounded by it).
  for (const auto& [f0, zeta, duration] :
       {std::tuple{1.5, 0.4, 30.0}, std::tuple{3.0, 0.3, 15.0}, std::tuple{6.0, 0.3, 8.0}}) {
    double lo = 1e9, hi = 0.0;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      motion::SynthOptions o;
      o.f0 = f0, o.zeta = zeta, o.duration = duration, o.seed = seed;
      const double r = smoothed_peak(motion::synthesize(o).motion, f0) / (motion::kanai_tajimi_peak(zeta) * f0);
      lo = std::min(lo, r), hi = std::max(hi, r);
    }
    std::printf("f0 = %g Hz, zeta = %g, %g s: smoothed peak / (r_p f0) in %.3f .. %.3f over 20 seeds\n", f0, zeta,
                duration, lo, hi);
    EXPECT_GT(lo, 0.65);
    EXPECT_LT(hi, 1.35);
  }
}

TEST(Synthetic, TheBundledRecordsAreWhatTheirHeadersSay) {
  int checked = 0;
  for (const char* name : {"kt_f1.5_30s.AT2", "kt_f3_15s.AT2", "kt_f6_8s.AT2"}) {
    SCOPED_TRACE(name);
    const auto loaded = io::read_motion(std::string(LIQUEFY_SOURCE_DIR) + "/models/motions/" + name);
    ASSERT_EQ(loaded.header.size(), 3u);
    const std::string& params = loaded.header[1];
    motion::SynthOptions o;
    o.pga_g = header_number(params, "pga");
    o.duration = header_number(params, "duration");
    o.seed = static_cast<std::uint64_t>(header_number(params, "seed"));
    o.f0 = header_number(params, "f0");
    o.zeta = header_number(params, "zeta");
    o.dt = header_number(params, "dt");
    ASSERT_GT(o.pga_g, 0.0) << params;
    const auto im = motion::intensity_measures(loaded.motion);
    // %.9E in g: 5e-10 relative.
    EXPECT_NEAR(im.pga_g, o.pga_g, 1e-9 * o.pga_g);
    EXPECT_NEAR(loaded.motion.duration(), o.duration, 1e-9 * o.duration);
    EXPECT_NEAR(loaded.motion.dt, o.dt, 1e-12);
    const auto again = motion::synthesize(o);
    ASSERT_EQ(again.motion.size(), loaded.motion.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < again.motion.size(); ++i)
      worst = std::max(worst, std::abs(again.motion.a[i] - loaded.motion.a[i]));
    EXPECT_LE(worst, 1e-9 * o.pga_g * standard_gravity) << "regenerated from the header's parameters";
    const double peak = smoothed_peak(loaded.motion, o.f0), want = motion::kanai_tajimi_peak(o.zeta) * o.f0;
    EXPECT_NEAR(peak, want, 0.35 * want) << "smoothed spectral peak";
    ++checked;
  }
  EXPECT_EQ(checked, 3);
}
