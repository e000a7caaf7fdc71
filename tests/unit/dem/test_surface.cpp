// dem::surface_beside on hand-placed grains: the mean of each column's highest grain centre,
// columns 2 r_mean wide from 1 to 3 intruder radii either side, grains under or over the
// intruder and beyond 3 radii left out, columns not wholly inside the box left out.
#include <gtest/gtest.h>

#include "liquefy/dem/bed.hpp"

using namespace liquefy::dem;

namespace {

constexpr double rb = 0.012, r_mean = 0.002, xb = 0.05, w = 2 * r_mean;  // 6 columns a side

// Column k (0 nearest) on `side` (-1 left, +1 right): its centre.
double column_x(int side, int k) { return xb + side * (rb + (k + 0.5) * w); }

Particles bed_with_intruder() {
  Particles p;
  for (int side : {-1, 1})
    for (int k = 0; k < 6; ++k) {
      p.add(column_x(side, k), 0.060 + 0.001 * k + (side > 0 ? 0.0005 : 0.0), r_mean, 1050, 2e-4);  // the column's top
      p.add(column_x(side, k), 0.055, r_mean, 1050, 2e-4);                                          // below it
    }
  p.add(xb + 0.3 * rb, 0.100, r_mean, 1050, 2e-4);      // over the intruder: not the surface
  p.add(xb - 0.9 * rb, 0.040, r_mean, 1050, 2e-4);      // under it
  p.add(xb + rb + 6.2 * w, 0.200, r_mean, 1050, 2e-4);  // beyond 3 radii
  p.add(xb, 0.070, rb, 1000, 2e-4);                     // the intruder, last
  return p;
}

}  // namespace

TEST(SurfaceBeside, MeanOfTheColumnTopsBesideTheIntruder) {
  const Particles p = bed_with_intruder();
  const auto s = surface_beside(p, p.size() - 1, r_mean, 0.0, 0.10);
  ASSERT_TRUE(s.has_value());
  // Tops 0.060 + 0.001 k on the left and 0.0005 more on the right, k = 0..5: mean 0.0625 + 0.00025.
  EXPECT_NEAR(*s, 0.06275, 1e-12);
}

TEST(SurfaceBeside, ColumnsNotWhollyInsideTheBoxAreLeftOut) {
  const Particles p = bed_with_intruder();
  // Right wall at 0.08: the right columns end at xb + rb + (k + 1) w <= 0.08 for k <= 3 only.
  const auto s = surface_beside(p, p.size() - 1, r_mean, 0.0, 0.08);
  ASSERT_TRUE(s.has_value());
  double sum = 0;
  for (int k = 0; k < 6; ++k) sum += 0.060 + 0.001 * k;
  for (int k = 0; k < 4; ++k) sum += 0.0605 + 0.001 * k;
  EXPECT_NEAR(*s, sum / 10, 1e-12);
}

TEST(SurfaceBeside, NothingWhenNoColumnHoldsAGrain) {
  Particles p;
  p.add(xb + 0.5 * rb, 0.05, r_mean, 1050, 2e-4);  // only under the intruder
  p.add(xb, 0.07, rb, 1000, 2e-4);
  EXPECT_FALSE(surface_beside(p, p.size() - 1, r_mean, 0.0, 0.10).has_value());
}
