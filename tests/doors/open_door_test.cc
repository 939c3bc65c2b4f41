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

TEST(OpenDoorTest, BadFramesAreInputErrors) {
  const cv::Mat a(240, 320, CV_8UC1, cv::Scalar(0)), b(120, 160, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(PostPlaneTest(a, b, Door()), InputError);
  const OpenDoorEvidence flat = PostPlaneTest(a, a, Door());
  EXPECT_FALSE(flat.valid);  // nothing to track on a blank image
}

}  // namespace
}  // namespace otsv::doors
