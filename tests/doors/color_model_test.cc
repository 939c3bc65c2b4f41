// The wall and door colour models of Sec. 5.6 on the synthetic wall with a door of known
// geometry (synthetic_door.h): the learnt wall model must match the wall's colour and not
// the door's, and the door model the other way round.

#include <gtest/gtest.h>

#include "otsv/base/error.h"
#include "otsv/doors/color_model.h"
#include "otsv/doors/tracker.h"
#include "synthetic_door.h"

namespace otsv::doors {
namespace {

using testing::Calibration;
using testing::MakeSyntheticDoor;
using testing::UprightDoor;

// cross: the most a model may share with the other kind's colour.
void ExpectModelsMatch(const ColorModel& m, const DoorScene& scene, const DoorHypothesis& door, double cross) {
  ASSERT_TRUE(m.wall.has_value());
  ASSERT_TRUE(m.door.has_value());
  // The plain wall left of the door, and the door's leaf.
  const ColorHistogram wall = DoorColorHistogram(scene, UprightDoor(2, door.x_l - 4, 10, 150));
  const ColorHistogram leaf = DoorColorHistogram(scene, door);
  EXPECT_GT(ColorAffinity(wall, *m.wall), 0.7);
  EXPECT_LT(ColorAffinity(leaf, *m.wall), cross);
  EXPECT_GT(ColorAffinity(leaf, *m.door), 0.7);
  EXPECT_LT(ColorAffinity(wall, *m.door), cross);
}

TEST(ColorModelTest, AbsoluteWidthFindsTheDoorAndTheWall) {
  const auto s = MakeSyntheticDoor();
  const DoorScene scene = BuildDoorScene(s.image, Calibration());
  ColorModelBuilder builder({});
  builder.AddFrame(scene);
  const ColorModel m = builder.Model();
  EXPECT_GE(m.door_regions, 1);
  EXPECT_GE(m.wall_regions, 1);
  ExpectModelsMatch(m, scene, s.door, 0.2);
}

TEST(ColorModelTest, PreDetectionWithoutColourFindsTheDoorAndTheWall) {
  const auto s = MakeSyntheticDoor();
  const DoorScene scene = BuildDoorScene(s.image, Calibration());
  ColorModelOptions o;
  o.method = ColorModelMethod::kPreDetection;
  ColorModelBuilder builder(o);
  builder.AddFrame(scene);
  // The detected door takes in a strip of wall beside the leaf (measured: 0.23 shared).
  ExpectModelsMatch(builder.Model(), scene, s.door, 0.3);
}

TEST(ColorModelTest, AbsoluteWidthNeedsTheFloorCalibration) {
  const auto s = MakeSyntheticDoor();
  ColorModelBuilder builder({});
  EXPECT_THROW(builder.AddFrame(BuildDoorScene(s.image, std::nullopt)), InputError);
}

}  // namespace
}  // namespace otsv::doors
