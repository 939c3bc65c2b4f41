// BSFS on a short rendered stereo sequence of the person_follow scenario, with the
// simulator's ground truth: segmentation isolates the person (its box centre and
// disparity), and the command turns towards it.

#include "otsv/person/bsfs.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "otsv/image/synthetic.h"
#include "otsv/io/logged_run.h"
#include "otsv/sim/person_sequence.h"
#include "otsv/sim/robot.h"
#include "test_util.h"

namespace otsv::person {
namespace {

using ::testing::HasSubstr;

// The share of a sequence's frames scored from first_scored on in which BSFS's box centre
// lies within 20 px of the true one (lost frames count as misses); BSFS starts from the
// first true box when from_first_box, else finds the person itself.
double CentredShare(const io::LoggedRun& run, const std::vector<sim::PersonCsvRow>& rows, const BsfsOptions& o,
                    bool from_first_box, std::size_t first_scored, image::ColorMode mode) {
  BsfsTracker bsfs(o);
  int centred = 0, frames = 0;
  for (std::size_t k = 0; k < run.frames.size(); ++k) {
    const cv::Mat left = io::LoadFrameImage(run, k, 0, mode), right = io::LoadFrameImage(run, k, 1, mode);
    const BsfsFrame f = k == 0 && from_first_box ? bsfs.Initialize(left, right, rows[0].box_left)
                                                 : bsfs.Process(left, right);
    if (k < first_scored) continue;
    ++frames;
    if (!f.track.found) continue;
    const cv::Rect2d& gt = rows[k].box_left;
    const double ex = f.track.box.x + 0.5 * f.track.box.width - (gt.x + 0.5 * gt.width);
    const double ey = f.track.box.y + 0.5 * f.track.box.height - (gt.y + 0.5 * gt.height);
    centred += std::hypot(ex, ey) <= 20.0;
  }
  return static_cast<double>(centred) / frames;
}

class BsfsSimTest : public testing::TempDirTest {
 protected:
  void SetUp() override {
    testing::TempDirTest::SetUp();
    sim::PersonSequenceOptions o;
    o.frames = 30;
    o.seed = 3;
    sim::WritePersonSequence(o, dir_ / "seq");
    run_ = io::ReadLoggedRun(dir_ / "seq");
    rows_ = sim::ReadPersonCsv(dir_ / "seq" / "person.csv");
  }
  io::LoggedRun run_;
  std::vector<sim::PersonCsvRow> rows_;
};

TEST_F(BsfsSimTest, FindsAndTracksThePersonFromTheFaceAndDisparity) {
  if (!std::filesystem::exists(DefaultFaceCascadePath())) GTEST_SKIP() << "opencv-data is not installed";
  BsfsTracker bsfs(BsfsOptions{});
  int tracking = 0, centred = 0, disparity_ok = 0, first_tracking = -1;
  for (std::size_t k = 0; k < run_.frames.size(); ++k) {
    const BsfsFrame f = bsfs.Process(io::LoadFrameImage(run_, k, 0), io::LoadFrameImage(run_, k, 1));
    if (!f.track.found) continue;
    if (first_tracking < 0) first_tracking = static_cast<int>(k);
    ++tracking;
    const cv::Rect2d& gt = rows_[k].box_left;
    const double ex = f.track.box.x + 0.5 * f.track.box.width - (gt.x + 0.5 * gt.width);
    centred += std::abs(ex) <= 20.0;
    disparity_ok += std::abs(f.track.disparity_px - rows_[k].rig_disparity_px) <= 0.15 * rows_[k].rig_disparity_px;
    // Every kept feature lies inside the person's true box (the segmentation's job).
    int inside = 0;
    for (const cv::Point2f& p : f.track.features) inside += gt.contains(cv::Point2d(p.x, p.y));
    EXPECT_GE(inside, 0.9 * static_cast<double>(f.track.features.size())) << "frame " << k;
  }
  // The person faces the robot at the start: the face detector initialises at frame 0.
  EXPECT_EQ(first_tracking, 0);
  EXPECT_GE(tracking, 27);
  EXPECT_GE(centred, 0.9 * tracking);
  EXPECT_GE(disparity_ok, 0.9 * tracking);
}

TEST_F(BsfsSimTest, TracksFromTheFirstBoxWithoutTheFace) {
  // From a box (the open-loop eval's initialisation), without the face detector: the
  // disparity comes from the box's centre, and tracking follows the person.
  BsfsOptions o;
  o.use_face = false;
  BsfsTracker bsfs(o);
  const BsfsFrame first = bsfs.Initialize(io::LoadFrameImage(run_, 0, 0), io::LoadFrameImage(run_, 0, 1), rows_[0].box_left);
  ASSERT_TRUE(first.track.found);
  EXPECT_NEAR(first.track.disparity_px, rows_[0].rig_disparity_px, 0.15 * rows_[0].rig_disparity_px);
  int centred = 0;
  for (std::size_t k = 1; k < run_.frames.size(); ++k) {
    const BsfsFrame f = bsfs.Process(io::LoadFrameImage(run_, k, 0), io::LoadFrameImage(run_, k, 1));
    const cv::Rect2d& gt = rows_[k].box_left;
    if (f.track.found) centred += std::abs(f.track.box.x + 0.5 * f.track.box.width - (gt.x + 0.5 * gt.width)) <= 20.0;
  }
  EXPECT_GE(centred, static_cast<int>(0.9 * (run_.frames.size() - 1)));
}

// The box from the person's geometry (BsfsOptions::box_from_geometry), on the white-shirt
// sequence of `otsv sim person --seed 1` (the README's open-loop table) with no initial
// box: BSFS starts from the face at frame 0, loses the person when they turn round at
// frame 78 and finds the body again. With the geometry learnt from the face, the
// re-detected box has the person's size and place (centre within 20 px in 0.97 of the
// frames); without it, the box of the features' extent and median flow sits off the
// body (within 20 px in none: 0.000 in the README before the change).
TEST(BsfsGeometryTest, TheReDetectedBoxHasThePersonsSizeAndPlace) {
  if (!std::filesystem::exists(DefaultFaceCascadePath())) GTEST_SKIP() << "opencv-data is not installed";
  const std::filesystem::path dir = testing::MakeTempDir("bsfs_geometry");
  sim::PersonSequenceOptions so;  // seed 1: white shirt, 0.8 m/s, 300 frames
  sim::WritePersonSequence(so, dir / "seq");
  const io::LoggedRun run = io::ReadLoggedRun(dir / "seq");
  const std::vector<sim::PersonCsvRow> rows = sim::ReadPersonCsv(dir / "seq" / "person.csv");
  auto centred_share = [&](bool geometry) {
    BsfsOptions o;
    o.box_from_geometry = geometry;
    // From frame 100 on: after the re-detection.
    return CentredShare(run, rows, o, /*from_first_box=*/false, 100, image::ColorMode::kGray);
  };
  const double with = centred_share(true), without = centred_share(false);
  EXPECT_GE(with, 0.9);
  EXPECT_LE(without, 0.1);
  std::filesystem::remove_all(dir);
}

// The horizon of the rig's tilt (HorizonRowFraction) against the simulator's projection: a
// point 1 km ahead at the left camera's height, seen from the person_follow rig (tilted up
// 4 degrees) on a level robot, lies on that row; a level camera's horizon is the middle
// row; a wide-angle camera has none.
TEST(BsfsGeometryTest, TheHorizonRowIsWhereTheRigsCameraSeesTheHorizon) {
  const std::filesystem::path dir = testing::MakeTempDir("bsfs_horizon");
  sim::PersonSequenceOptions so;
  so.frames = 1;
  sim::WritePersonSequence(so, dir / "seq");
  const io::CameraInfo left = io::ReadLoggedRun(dir / "seq").info.cameras.at(0);
  std::filesystem::remove_all(dir);
  ASSERT_LT(left.mount.pitch_rad, -0.05);  // looking up
  const Eigen::Isometry3d world_from_camera = sim::WorldFromCamera(Pose2{}, left.mount);
  const Eigen::Vector3d far = world_from_camera.inverse() * Eigen::Vector3d(1000.0, left.mount.y_m, left.mount.z_m);
  const double row = left.fy_px * far.y() / far.z() + left.cy_px + 0.5;  // the boxes' corner convention
  ASSERT_TRUE(HorizonRowFraction(left).has_value());
  EXPECT_NEAR(*HorizonRowFraction(left) * left.height_px, row, 0.05);
  EXPECT_GT(row, 0.6 * left.height_px);  // below the middle: 147 of 240
  EXPECT_NEAR(WithCameraHorizon(BsfsOptions{}, left).horizon_row_fraction, row / left.height_px, 1e-12);

  io::CameraInfo level = left;
  level.mount.pitch_rad = 0.0;
  EXPECT_DOUBLE_EQ(*HorizonRowFraction(level), 0.5);
  io::CameraInfo wide = left;
  wide.model = io::CameraModel::kWide;
  EXPECT_FALSE(HorizonRowFraction(wide).has_value());
  EXPECT_DOUBLE_EQ(WithCameraHorizon(BsfsOptions{}, wide).horizon_row_fraction, BsfsOptions{}.horizon_row_fraction);
}

// The colour check (BsfsOptions::colour_check) on the shirt coloured like the background
// (Fig. 4.7; `otsv sim person --seed 2 --shirt background --speed 0.5`, the README's
// open-loop table), initialised from the first true box: the shirt's histogram lies close
// to the background's beside it, so the check stays off and BSFS keeps the person as
// without it (measured: centre within 20 px in 0.983 of the frames either way). Used
// regardless (colour_min_contrast 0), the check slides the re-acquired box along the wall
// the shirt matches (0.830).
TEST(BsfsColourTest, AShirtColouredLikeTheBackgroundLeavesTheColourCheckOff) {
  const std::filesystem::path dir = testing::MakeTempDir("bsfs_colour");
  sim::PersonSequenceOptions so;
  so.seed = 2;
  so.shirt = sim::Shirt::kBackground;
  so.speed_mps = 0.5;
  sim::WritePersonSequence(so, dir / "seq");
  const io::LoggedRun run = io::ReadLoggedRun(dir / "seq");
  const std::vector<sim::PersonCsvRow> rows = sim::ReadPersonCsv(dir / "seq" / "person.csv");
  auto centred_share = [&](bool colour_check, double min_contrast) {
    BsfsOptions o;
    o.colour_check = colour_check;
    o.colour_min_contrast = min_contrast;
    return CentredShare(run, rows, o, /*from_first_box=*/true, 0, image::ColorMode::kBgr);  // colour
  };
  const double defaults = centred_share(BsfsOptions{}.colour_check, BsfsOptions{}.colour_min_contrast);
  const double off = centred_share(false, 0.0);
  const double regardless = centred_share(true, 0.0);
  EXPECT_TRUE(BsfsOptions{}.colour_check);
  EXPECT_GE(defaults, 0.95);
  EXPECT_DOUBLE_EQ(defaults, off);
  EXPECT_LT(regardless, 0.9);
  std::filesystem::remove_all(dir);
}

// The rig's disparity offset (BsfsOptions::estimate_disparity_offset) against the
// simulator's: the right camera's small yaw adds about rig_disparity_px - disparity_px to
// every disparity, by seed from -2.7 to +2.8 px. The estimate is the far background's
// disparity, so it lies at the offset or a little above it (the hall's far walls, 20-35 m
// away, are 0.6-1.1 px on this rig); the command of Eq. (4.5) takes the person's disparity
// less it, and without the estimate nothing is subtracted.
TEST(BsfsOffsetTest, TheRigsDisparityOffsetIsTheFarBackgroundsDisparity) {
  const std::filesystem::path dir = testing::MakeTempDir("bsfs_offset");
  double lowest = 1e9, highest = -1e9;
  for (const std::uint32_t seed : {1u, 2u, 4u}) {
    SCOPED_TRACE(seed);
    sim::PersonSequenceOptions so;
    so.seed = seed;
    so.frames = 61;  // three samples: frames 0, 30 and 60
    sim::WritePersonSequence(so, dir / "seq");
    const io::LoggedRun run = io::ReadLoggedRun(dir / "seq");
    const std::vector<sim::PersonCsvRow> rows = sim::ReadPersonCsv(dir / "seq" / "person.csv");
    BsfsOptions o;
    BsfsOptions none = o;
    none.estimate_disparity_offset = false;
    BsfsTracker bsfs(o), plain(none);
    BsfsFrame f, g;
    for (std::size_t k = 0; k < run.frames.size(); ++k) {
      const cv::Mat left = io::LoadFrameImage(run, k, 0), right = io::LoadFrameImage(run, k, 1);
      f = k == 0 ? bsfs.Initialize(left, right, rows[0].box_left) : bsfs.Process(left, right);
      g = k == 0 ? plain.Initialize(left, right, rows[0].box_left) : plain.Process(left, right);
    }
    const double truth = rows.back().rig_disparity_px - rows.back().disparity_px;
    lowest = std::min(lowest, truth);
    highest = std::max(highest, truth);
    EXPECT_GE(f.track.disparity_offset_px, truth - 0.3);
    EXPECT_LE(f.track.disparity_offset_px, truth + 1.2);
    EXPECT_EQ(g.track.disparity_offset_px, 0.0);
    ASSERT_TRUE(f.track.found);
    const double p = f.track.box.x + 0.5 * f.track.box.width - 160.0;
    const Command c = PersonCommand(p, f.track.disparity_px - f.track.disparity_offset_px, false, o.control);
    EXPECT_DOUBLE_EQ(f.command.v_mps, c.v_mps);
    EXPECT_DOUBLE_EQ(f.command.omega_radps, c.omega_radps);
    std::filesystem::remove_all(dir / "seq");
  }
  EXPECT_GT(highest - lowest, 1.5);  // the seeds' rigs differ
  std::filesystem::remove_all(dir);
}

TEST(BsfsInputTest, ImagesOfDifferentSizesAreAClearError) {
  BsfsOptions o;
  o.use_face = false;
  BsfsTracker bsfs(o);
  const cv::Mat left = image::MakeSyntheticTexture({320, 240}, 1);
  const cv::Mat right = image::MakeSyntheticTexture({300, 240}, 2);
  EXPECT_THAT(testing::InputErrorOf([&] { bsfs.Process(left, right); }), HasSubstr("differ in size"));
  EXPECT_THAT(testing::InputErrorOf([&] { bsfs.Process(left, cv::Mat()); }), HasSubstr("right image is empty"));
  bsfs.Process(left, left);
  const cv::Mat smaller = image::MakeSyntheticTexture({160, 120}, 3);
  EXPECT_THAT(testing::InputErrorOf([&] { bsfs.Process(smaller, smaller); }), HasSubstr("size changed"));
}

}  // namespace
}  // namespace otsv::person
