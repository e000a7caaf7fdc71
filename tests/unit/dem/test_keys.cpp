// What the DEM's cache and checkpoint keys tell apart: a packed bed is reused across shaking
// steps when its packing step is the same (the time-step study shakes one bed at several
// steps), but a run's checkpoint is resumed only under the same run: the shaking step and the
// run's other settings included.
#include <gtest/gtest.h>

#include "liquefy/dem/bed.hpp"

using namespace liquefy::dem;

TEST(DemKeys, OneBedServesSeveralStepsButACheckpointOnlyItsOwn) {
  DemScene a;
  a.time_step = 1e-6;
  a.packing_time_step = 1e-6;
  DemScene b = a;
  b.time_step = 5e-7;
  EXPECT_EQ(a.bed_key(), b.bed_key());  // the same packed bed
  EXPECT_NE(a.run_key(), b.run_key());  // not the same run
  // Without packing_time_step the bed is packed at the shaking step: another bed.
  DemScene c = a, d = b;
  c.packing_time_step.reset();
  d.packing_time_step.reset();
  EXPECT_NE(c.bed_key(), d.bed_key());
  // Each run setting that changes a trajectory changes the run key, not the bed's.
  for (auto edit : {+[](DemScene& s) { s.intruder_radius *= 1.1; }, +[](DemScene& s) { s.intruder_density += 10.0; },
                    +[](DemScene& s) { s.output_interval *= 2.0; }, +[](DemScene& s) { s.accel_window *= 2.0; },
                    +[](DemScene& s) { s.rest_energy *= 2.0; }, +[](DemScene& s) { s.floor_moves = !s.floor_moves; },
                    +[](DemScene& s) { s.settle_time = 2.0; }}) {
    DemScene e = a;
    edit(e);
    EXPECT_EQ(e.bed_key(), a.bed_key());
    EXPECT_NE(e.run_key(), a.run_key());
  }
}
