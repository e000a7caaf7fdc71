// h from the bed's surface beside the intruder, not from the fixed water level (issue 11,
// defect 5): the paper measures h "between the surface of the medium and the bottom of the
// intruder", and the intruder's immersed area, displaced, raises that surface.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "liquefy/dem/bed.hpp"
#include "liquefy/dem/run.hpp"
#include "liquefy/physics/isostasy.hpp"
#include "liquefy/physics/shape.hpp"

using namespace liquefy;
using namespace liquefy::dem;

// A 10 cm box of 300 grains (3 cm deep; packs in about 20 s on one core): wide enough for the
// band of 1 to 3 intruder radii beside the 12 mm intruder (6 columns a side) to lie inside it.
TEST(DemSurface, TheSurfaceBesideARestingIntruderRisesByAboutItsDisplacedAreaOverTheWidth) {
  DemScene s;  // the paper's grains and contacts, its intruder (r = 12 mm, 1000 kg/m^3) in water
  s.count = 300;
  s.box_width = 0.10;
  s.time_step = 1e-6;
  ASSERT_TRUE(s.problems().empty());
  const Bed bed = pack_bed(s, 1);
  // The same columns on the bed before the intruder came: a virtual one at the middle.
  Particles before = bed.grains;
  before.add(0.5 * s.box_width, bed.water_level + s.intruder_radius, s.intruder_radius, s.intruder_density, s.l());
  const auto surface_before = surface_beside(before, before.size() - 1, s.grain_radius, 0.0, s.box_width);
  ASSERT_TRUE(surface_before.has_value());

  const DemRun run(s, bed, ShakeSpec{0.0, 12.0, 0.001}, 1);
  ASSERT_TRUE(run.rest().rested) << run.rest().str();
  const DemRow& row = run.rows().front();
  const auto& p = run.engine().particles();
  // h_level is the old measure, from the fixed water level; h is from the surface beside it.
  EXPECT_DOUBLE_EQ(row.h_level, bed.water_level - (p.y.back() - p.r.back()));
  const double rise = row.h - row.h_level;  // m, the surface beside the intruder over the water level
  const double displaced = physics::immersed_volume(physics::Shape::disc(s.intruder_radius), row.h) / s.box_width;
  std::printf(
      "[surface] water level %.5f m, band before %.5f m, h %.5f m, h_level %.5f m: rise %.5f m, V_im / W %.5f m\n",
      bed.water_level, *surface_before, row.h, row.h_level, rise, displaced);
  // The intruder's immersed area goes somewhere: spread over the width, it lifts the surface
  // by V_im / W (2.0 mm here). The bed it disturbs also dilates, which adds: measured over
  // five 8-10 cm beds (seeds 1-3) the rise over V_im / W was 1.1 - 2.0 (1.24 on this one).
  // Below 0.9 the surface would not follow the displacement (h from the level gives 0);
  // above 2.3 the band would be taking grains heaped on the intruder for the surface.
  EXPECT_GT(rise, 0.9 * displaced);
  EXPECT_LT(rise, 2.3 * displaced);
  // The same against those columns before the intruder came, free of where the band's
  // roughness sits against the whole box's mean (the water level).
  EXPECT_GT(rise - (*surface_before - bed.water_level), 0.5 * displaced);
  EXPECT_LT(rise - (*surface_before - bed.water_level), 2.5 * displaced);
  // So h, from the raised surface, is deeper than h from the level; h0 and chi follow h.
  EXPECT_GT(row.h, row.h_level);
  const DemSummary sum = run.summary();
  EXPECT_DOUBLE_EQ(sum.h0, row.h);
  EXPECT_DOUBLE_EQ(sum.h0_level, row.h_level);
  EXPECT_DOUBLE_EQ(row.chi, 1.0);
}
