#include "otsv/doors/cues.h"

#include <gtest/gtest.h>

#include "otsv/base/error.h"
#include "synthetic_door.h"

namespace otsv::doors {
namespace {

using testing::Calibration;
using testing::MakeSyntheticDoor;

std::size_t I(Cue c) { return static_cast<std::size_t>(c); }

class CuesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    door_ = MakeSyntheticDoor();
    scene_ = BuildDoorScene(door_.image, Calibration());
    truth_ = ComputeCues(scene_, door_.door);
  }
  // The same rows on bare wall, left of the door: not a door.
  DoorHypothesis Wall() const {
    DoorHypothesis d = door_.door;
    d.x_l = 4;
    d.x_r = 70;
    return d;
  }
  testing::SyntheticDoor door_;
  DoorScene scene_;
  CueVector truth_;
};

TEST_F(CuesTest, EveryCueIsNormalised) {
  for (const DoorHypothesis& d : {door_.door, Wall()}) {
    for (double c : ComputeCues(scene_, d)) {
      EXPECT_GE(c, 0.0);
      EXPECT_LE(c, 1.0);
    }
  }
}

TEST_F(CuesTest, WidthAndRatioPreferTheTrueWidth) {
  // f1: 0.96 m on the floor; f2: width over hinge height = 0.96 / 0.30.
  EXPECT_GT(truth_[I(Cue::kWidth)], 0.9);
  EXPECT_GT(truth_[I(Cue::kRatio)], 0.8);
  DoorHypothesis narrow = door_.door;
  narrow.x_r = narrow.x_l + 0.6 * narrow.Width();
  const CueVector n = ComputeCues(scene_, narrow);
  EXPECT_LT(n[I(Cue::kWidth)], 0.05);
  EXPECT_LT(n[I(Cue::kRatio)], 0.05);
}

TEST_F(CuesTest, EdgeGradientColorGapAndBottomFavourTheDoor) {
  const CueVector wall = ComputeCues(scene_, Wall());
  EXPECT_GT(truth_[I(Cue::kEdgeGradient)], wall[I(Cue::kEdgeGradient)] + 0.2);
  EXPECT_GT(truth_[I(Cue::kColor)], wall[I(Cue::kColor)] + 0.2);
  EXPECT_GT(truth_[I(Cue::kBottomGap)], 0.9);
  EXPECT_LT(wall[I(Cue::kBottomGap)], 0.5);
  EXPECT_GT(truth_[I(Cue::kBottomEdge)], 0.8);  // bottoms on the wall-floor line
  DoorHypothesis high = door_.door;
  high.y_lb -= 25;
  high.y_rb -= 25;
  EXPECT_LT(ComputeCues(scene_, high)[I(Cue::kBottomEdge)], 0.05);
  // Lintel occluded and the hypothesis' tops at the image top: g2 agrees.
  EXPECT_GT(truth_[I(Cue::kTopEdge)], 0.9);
}

// g4 against a wall model (Sec. 5.6) instead of the door's flanks: a model learnt from the
// wall keeps the door apart from it as the flanks do; the door's own histogram as the
// model leaves nothing apart (Bhattacharyya coefficient 1).
TEST_F(CuesTest, ColorAgainstAWallModel) {
  DoorScene with_model = scene_;
  with_model.wall_model = DoorColorHistogram(scene_, Wall());
  const CueVector door = ComputeCues(with_model, door_.door);
  EXPECT_GT(door[I(Cue::kColor)], 0.8);
  EXPECT_NEAR(door[I(Cue::kColor)], truth_[I(Cue::kColor)], 0.1);
  EXPECT_LT(ComputeCues(with_model, Wall())[I(Cue::kColor)], 0.05);
  with_model.wall_model = DoorColorHistogram(scene_, door_.door);
  EXPECT_NEAR(ComputeCues(with_model, door_.door)[I(Cue::kColor)], 0.0, 1e-6);
}

TEST_F(CuesTest, TextureIsLowOnAnUntexturedLeaf) {
  DoorHypothesis poster;
  poster.x_l = 258;
  poster.x_r = 312;
  poster.y_lt = poster.y_rt = 0;
  poster.y_lb = poster.y_rb = 150;
  const CueVector p = ComputeCues(scene_, poster);
  EXPECT_GT(truth_[I(Cue::kTexture)], p[I(Cue::kTexture)] + 0.3);
}

TEST(KickPlateCue, FindsAPlateOnlyWhereThereIsOne) {
  const auto with = MakeSyntheticDoor(true);
  const auto without = MakeSyntheticDoor(false);
  const CueVector a = ComputeCues(BuildDoorScene(with.image, Calibration()), with.door);
  const CueVector b = ComputeCues(BuildDoorScene(without.image, Calibration()), without.door);
  EXPECT_GT(a[I(Cue::kKickPlate)], 0.5);
  EXPECT_LT(b[I(Cue::kKickPlate)], 0.05);
}

TEST(Uncalibrated, RatioCuesUseTheImageAlone) {
  // Without the poster, whose random lines would give a vanishing point (and so a horizon).
  const auto s = MakeSyntheticDoor(false, false);
  const DoorScene scene = BuildDoorScene(s.image, std::nullopt);
  EXPECT_NEAR(scene.horizon_row, 119.5, 1e-9);
  const CueVector c = ComputeCues(scene, s.door);
  // rho = 133 px / 41.6 px = 3.2 against the uncalibrated rho_hat 3.0, sigma 0.2.
  EXPECT_GT(c[I(Cue::kWidth)], 0.4);
  DoorHypothesis narrow = s.door;
  narrow.x_r = narrow.x_l + 0.6 * narrow.Width();
  EXPECT_LT(ComputeCues(scene, narrow)[I(Cue::kWidth)], 0.01);
}

TEST(BuildDoorScene, RefusesBadImages) {
  EXPECT_THROW(BuildDoorScene(cv::Mat(), std::nullopt), InputError);
  EXPECT_THROW(BuildDoorScene(cv::Mat(16, 16, CV_8UC3, cv::Scalar(0)), std::nullopt), InputError);
  EXPECT_THROW(BuildDoorScene(cv::Mat(240, 320, CV_32FC1, cv::Scalar(0)), std::nullopt), InputError);
}

}  // namespace
}  // namespace otsv::doors
