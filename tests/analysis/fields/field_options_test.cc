// The field options' windows follow the image scale: a rig with fewer pixels per mm on the tube
// reads strain over proportionally wider windows (every window by the same factor), a rig with
// as many or more keeps them as given, and 0 turns the widening off.
#include <gtest/gtest.h>

#include "analysis/fields/field_options.h"
#include "core/util/options.h"

namespace tubescope {
namespace {

TEST(FieldOptions, WindowsWidenWhereTheImageHasFewerPixelsPerMm) {
  FieldOptions o;
  o.min_window_px = 33.;
  o.strain.window_mm = 20.;
  o.strain.max_window_mm = 32.;
  o.strain.cubic_window_mm = 50.;
  o.smoothing_window_mm = 30.;
  const FieldOptions low = o.ForImageScale(1.1);  // 33 px are 30 mm there: 1.5 times wider
  EXPECT_DOUBLE_EQ(low.strain.window_mm, 30.);
  EXPECT_DOUBLE_EQ(low.strain.max_window_mm, 48.);
  EXPECT_DOUBLE_EQ(low.strain.cubic_window_mm, 75.);
  EXPECT_DOUBLE_EQ(low.smoothing_window_mm, 45.);
  EXPECT_EQ(low.grid_step_px, o.grid_step_px);    // the grid is not a window
  const FieldOptions high = o.ForImageScale(3.);  // 20 mm are 60 px: as given
  EXPECT_DOUBLE_EQ(high.strain.window_mm, 20.);
  EXPECT_DOUBLE_EQ(high.smoothing_window_mm, 30.);
  EXPECT_DOUBLE_EQ(o.ForImageScale(0.).strain.window_mm, 20.);  // scale unknown
  o.min_window_px = 0.;
  EXPECT_DOUBLE_EQ(o.ForImageScale(1.1).strain.window_mm, 20.);
  o.min_window_px = -1.;
  EXPECT_THROW(o.Check(), OptionError);
}

}  // namespace
}  // namespace tubescope
