// The post-plane test of open doors (Sec. 5.7) on synthetic frame pairs of known motion: the
// camera moves along a wall, so the wall (and a closed door's leaf, in the wall's plane)
// shifts by 6 px between the frames, while a room seen through an open door, three times
// farther away, shifts by 2 px. The homography of the post plane must explain the posts
// and, for the closed door only, the region between them.

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <random>

#include "otsv/base/error.h"
#include "otsv/doors/open_door.h"
#include "synthetic_door.h"

namespace otsv::doors {
namespace {

// Smooth random texture with corners to track.
cv::Mat Texture(cv::Size size, std::uint32_t seed, double mean) {
  cv::Mat noise(size, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 60.0);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 2.0);
  cv::Mat out;
  noise.convertTo(out, CV_8U, 1.0, mean);
  return out;
}

constexpr int kXl = 100, kXr = 220, kTop = 20, kBottom = 220;

// The frame when the camera has moved so that the wall shifted by `wall_px` and the room
// behind the opening by `room_px` (both to the left).
cv::Mat Frame(const cv::Mat& wall, const cv::Mat& room, double wall_px, double room_px, bool open) {
  auto shifted = [](const cv::Mat& m, double dx) {
    cv::Mat out;
    const cv::Mat a = (cv::Mat_<double>(2, 3) << 1, 0, -dx, 0, 1, 0);
    cv::warpAffine(m, out, a, cv::Size(320, 240), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    return out;
  };
  cv::Mat image = shifted(wall, wall_px);
  if (open) {
    const cv::Mat behind = shifted(room, room_px);
    // The opening moves with the wall.
    const int x0 = static_cast<int>(std::lround(kXl - wall_px)), x1 = static_cast<int>(std::lround(kXr - wall_px));
    behind(cv::Rect(x0, kTop, x1 - x0, kBottom - kTop)).copyTo(image(cv::Rect(x0, kTop, x1 - x0, kBottom - kTop)));
  }
  return image;
}

DoorHypothesis Door() { return testing::UprightDoor(kXl, kXr, kTop, kBottom); }

TEST(OpenDoorTest, TheRoomBehindAnOpenDoorIsOffThePostPlane) {
  const cv::Mat wall = Texture({400, 240}, 1, 128), room = Texture({400, 240}, 2, 90);
  const OpenDoorEvidence open = PostPlaneTest(Frame(wall, room, 0, 0, true), Frame(wall, room, 6, 2, true), Door());
  ASSERT_TRUE(open.valid) << open.post_points << " post, " << open.inner_points << " inner points";
  EXPECT_GT(open.post_inliers, 0.8 * open.post_points);
  // The wall's motion: 6 px to the left, at the posts.
  for (const double x : {kXl - 5.0, kXr + 5.0}) {
    const Eigen::Vector3d p = open.post_homography * Eigen::Vector3d(x, 120.0, 1.0);
    EXPECT_NEAR(p.x() / p.z(), x - 6.0, 0.3) << "x " << x;
    EXPECT_NEAR(p.y() / p.z(), 120.0, 0.3) << "x " << x;
  }
  EXPECT_GT(open.off_plane_fraction, 0.8);

  const OpenDoorEvidence closed = PostPlaneTest(Frame(wall, room, 0, 0, false), Frame(wall, room, 6, 2, false), Door());
  ASSERT_TRUE(closed.valid);
  EXPECT_LT(closed.off_plane_fraction, 0.2);
}

// A plain wall: only two small textured patches near the posts, too few points for the
// homography alone; the door frame's edges make the posts lines to track. With the posts as
// line correspondences (Algorithm Homography with m = 2 lines) the test decides again.
cv::Mat PlainWallFrame(const cv::Mat& leaf, const cv::Mat& room, double wall_px, double room_px, bool open) {
  cv::Mat wall(240, 400, CV_8UC1, cv::Scalar(170));
  wall(cv::Rect(kXl - 8, kTop - 8, 8, kBottom - kTop + 8)).setTo(60);  // the frame
  wall(cv::Rect(kXr, kTop - 8, 8, kBottom - kTop + 8)).setTo(60);
  wall(cv::Rect(kXl - 8, kTop - 8, kXr - kXl + 16, 8)).setTo(60);
  // Inside the post bands (OpenDoorOptions::post_band_px, 14 px), beside the frame.
  Texture({6, 6}, 3, 128).copyTo(wall(cv::Rect(kXl - 14, 60, 6, 6)));
  Texture({6, 6}, 4, 128).copyTo(wall(cv::Rect(kXr + 8, 170, 6, 6)));
  leaf(cv::Rect(kXl, kTop, kXr - kXl, kBottom - kTop)).copyTo(wall(cv::Rect(kXl, kTop, kXr - kXl, kBottom - kTop)));
  return Frame(wall, room, wall_px, room_px, open);
}

TEST(OpenDoorTest, ThePostsAsLinesDecideWhereTooFewPointsCan) {
  const cv::Mat leaf = Texture({400, 240}, 5, 110), room = Texture({400, 240}, 2, 90);
  OpenDoorOptions points_only;  // min_post_points 8
  points_only.post_lines = PostLines::kNever;
  OpenDoorOptions with_lines = points_only;
  with_lines.post_lines = PostLines::kWhenPointsAreFew;
  for (const bool open : {true, false}) {
    SCOPED_TRACE(open ? "open" : "closed");
    const cv::Mat a = PlainWallFrame(leaf, room, 0, 0, open), b = PlainWallFrame(leaf, room, 6, 2, open);
    const OpenDoorEvidence p = PostPlaneTest(a, b, Door(), points_only);
    EXPECT_FALSE(p.valid) << p.post_points << " post points";
    EXPECT_GE(p.post_points, 4);
    EXPECT_LT(p.post_points, points_only.min_post_points);
    const OpenDoorEvidence l = PostPlaneTest(a, b, Door(), with_lines);
    ASSERT_TRUE(l.valid) << l.post_points << " post points, " << l.post_lines << " lines";
    EXPECT_EQ(l.post_lines, 2);
    EXPECT_EQ(l.post_line_inliers, 2);
    // The wall's motion at the posts: 6 px to the left.
    for (const double x : {kXl - 5.0, kXr + 5.0}) {
      for (const double y : {60.0, 180.0}) {
        const Eigen::Vector3d q = l.post_homography * Eigen::Vector3d(x, y, 1.0);
        EXPECT_NEAR(q.x() / q.z(), x - 6.0, 0.5) << x << ", " << y;
        EXPECT_NEAR(q.y() / q.z(), y, 1.0) << x << ", " << y;
      }
    }
    if (open) {
      EXPECT_GT(l.off_plane_fraction, 0.8);
    } else {
      EXPECT_LT(l.off_plane_fraction, 0.2);
    }
  }
}

TEST(OpenDoorTest, BadFramesAreInputErrors) {
  const cv::Mat a(240, 320, CV_8UC1, cv::Scalar(0)), b(120, 160, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(PostPlaneTest(a, b, Door()), InputError);
  const OpenDoorEvidence flat = PostPlaneTest(a, a, Door());
  EXPECT_FALSE(flat.valid);  // nothing to track on a blank image
}

}  // namespace
}  // namespace otsv::doors
