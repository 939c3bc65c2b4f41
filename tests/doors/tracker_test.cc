// Door tracking (Sec. 5.8): the affinities of Eq. (5.29)-(5.32) against hand-computed
// values, and the tracker on a synthetic wall panning past the camera with two doors of
// known position: confirmation after T detections, identities kept when the detections
// come in another order, a door carried by its tracked edges while undetected (to the
// truth within a pixel), tracking ended after T frames without a detection, and a door
// seen again soon after revived with its identity.

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <random>

#include "otsv/base/error.h"
#include "otsv/doors/tracker.h"
#include "synthetic_door.h"

namespace otsv::doors {
namespace {

using testing::UprightDoor;

TEST(DoorAffinityTest, ColorIsTheHistogramIntersectionOfEq532) {
  ColorHistogram a{}, b{};
  a[0] = 0.5f;
  a[1] = 0.5f;
  b[1] = 0.25f;
  b[2] = 0.75f;
  EXPECT_DOUBLE_EQ(ColorAffinity(a, a), 1.0);
  EXPECT_DOUBLE_EQ(ColorAffinity(a, b), 0.25);  // min(0.5, 0.25) / (0.5 + 0.5)
  ColorHistogram empty{};
  EXPECT_DOUBLE_EQ(ColorAffinity(empty, a), 0.0);
}

TEST(DoorAffinityTest, PositionAndSizeFollowEq530And531) {
  DoorTrackerOptions o;
  const DoorHypothesis a = UprightDoor(100, 200, 10, 150);
  EXPECT_DOUBLE_EQ(PositionAffinity(a, a, o), 1.0);
  EXPECT_DOUBLE_EQ(SizeAffinity(a, a, o), 1.0);
  // sigma_pos = 0.5 x 100 px: a shift of 50 px gives exp(-1).
  EXPECT_NEAR(PositionAffinity(a, UprightDoor(150, 250, 10, 150), o), std::exp(-1.0), 1e-12);
  EXPECT_NEAR(PositionAffinity(a, UprightDoor(100, 200, 60, 200), o), std::exp(-1.0), 1e-12);
  // A door 30 px wider (mean width 115, sigma 34.5) and as tall.
  const double sigma = 0.3 * 115.0;  // sigma_size_frac x the mean width
  EXPECT_NEAR(SizeAffinity(a, UprightDoor(85, 215, 10, 150), o), std::exp(-(30.0 * 30.0) / (sigma * sigma)), 1e-12);
}

TEST(DoorTrackerTest, RejectsBadOptionsAndSizeChanges) {
  DoorTrackerOptions o;
  o.confirm_frames = 0;
  EXPECT_THROW(DoorTracker{o}, InputError);
  DoorTracker tracker;
  DoorScene a;
  a.width = 320;
  a.height = 240;
  a.gray = cv::Mat(240, 320, CV_8UC1, cv::Scalar(100));
  a.color_bin = cv::Mat(240, 320, CV_16U, cv::Scalar(0));
  tracker.Update(a, {});
  DoorScene b = a;
  b.width = 160;
  b.gray = cv::Mat(240, 160, CV_8UC1, cv::Scalar(100));
  EXPECT_THROW(tracker.Update(b, {}), InputError);
}

// A wall 600 px wide with grey noise texture, two doors (blue-grey and red-brown, with
// darker casings), seen through a 320 x 240 window that pans 4.5 px to the right per frame.
class PanningWall {
 public:
  PanningWall() : wall_(240, 600, CV_8UC3) {
    std::mt19937 rng(5);
    std::normal_distribution<double> n(0.0, 6.0);
    for (int y = 0; y < wall_.rows; ++y) {
      for (int x = 0; x < wall_.cols; ++x) {
        const int g = static_cast<int>(std::clamp(180.0 + n(rng), 0.0, 255.0));
        wall_.at<cv::Vec3b>(y, x) = y < 200 ? cv::Vec3b(g, g, g) : cv::Vec3b(g / 2, g / 2, g / 3);
      }
    }
    Paint(kDoorA, cv::Scalar(150, 90, 60));
    Paint(kDoorB, cv::Scalar(40, 60, 140));
  }
  static constexpr double kStepPx = 4.5;
  static constexpr int kDoorA = 60, kDoorB = 200;  // left edges on the wall, 80 px wide
  static constexpr int kDoorWidth = 80, kDoorTop = 30, kDoorBottom = 199;

  // Frame k: the window starts at k * kStepPx on the wall.
  DoorScene Frame(int k) const {
    cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, -k * kStepPx, 0, 1, 0);
    cv::Mat image;
    cv::warpAffine(wall_, image, m, cv::Size(320, 240), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    return BuildDoorScene(image, std::nullopt);
  }
  // The truth of door `left` (kDoorA or kDoorB) in frame k: pixel-centre columns of its edges.
  static DoorHypothesis Truth(int left, int k) {
    return UprightDoor(left - 0.5 - k * kStepPx, left + kDoorWidth - 0.5 - k * kStepPx, kDoorTop, kDoorBottom);
  }

 private:
  void Paint(int left, const cv::Scalar& colour) {
    cv::rectangle(wall_, cv::Rect(left - 6, kDoorTop - 6, kDoorWidth + 12, kDoorBottom - kDoorTop + 7),
                  cv::Scalar(60, 60, 60), cv::FILLED);
    cv::Mat leaf = wall_(cv::Rect(left, kDoorTop, kDoorWidth, kDoorBottom - kDoorTop + 1));
    cv::Mat noise(leaf.size(), CV_8UC3);
    cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(5));
    leaf.setTo(colour);
    leaf += noise;
  }
  cv::Mat wall_;
};

const TrackedDoor* WithId(const std::vector<TrackedDoor>& doors, int id) {
  for (const TrackedDoor& d : doors) {
    if (d.id == id) return &d;
  }
  return nullptr;
}

// revive: DoorTrackerOptions::revive_frames on (the default) or off.
void RunPanningWall(bool revive) {
  const PanningWall wall;
  DoorTrackerOptions options;  // T = 3 for both
  if (!revive) options.revive_frames = 0;
  DoorTracker tracker(options);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> jitter(-1.5, 1.5);
  auto detected = [&](int left, int k) {
    DoorHypothesis d = PanningWall::Truth(left, k);
    d.x_l += jitter(rng);
    d.x_r += jitter(rng);
    return d;
  };
  int id_a = -1, id_b = -1;
  for (int k = 0; k < 16; ++k) {
    const DoorScene scene = wall.Frame(k);
    std::vector<DoorHypothesis> detections;
    // Door A is detected in frames 0-5 and 9-10; B in every frame but 12-15 (the end).
    const bool a_seen = k <= 5 || k == 9 || k == 10;
    if (a_seen) detections.push_back(detected(PanningWall::kDoorA, k));
    if (k < 12) detections.push_back(detected(PanningWall::kDoorB, k));
    // A one-frame false detection on the plain wall at frame 4.
    if (k == 4) detections.push_back(UprightDoor(290, 312, 40, 190));
    // Frames alternate the order of the detections: identities must not depend on it.
    if (k % 2 == 1) std::reverse(detections.begin(), detections.end());
    const std::vector<TrackedDoor>& doors = tracker.Update(scene, detections);

    if (k == 0) {
      ASSERT_EQ(doors.size(), 2u);
      for (const TrackedDoor& d : doors) EXPECT_FALSE(d.tracked) << "tracked before T = 3 detections";
      id_a = doors[0].door.x_l < doors[1].door.x_l ? doors[0].id : doors[1].id;
      id_b = doors[0].door.x_l < doors[1].door.x_l ? doors[1].id : doors[0].id;
    }
    const TrackedDoor* a = WithId(doors, id_a);
    const TrackedDoor* b = WithId(doors, id_b);
    if (k == 1) {
      ASSERT_NE(a, nullptr);
      EXPECT_FALSE(a->tracked);
    }
    if (k >= 2 && k < 12) {
      ASSERT_NE(b, nullptr) << "frame " << k;
      EXPECT_TRUE(b->tracked) << "frame " << k;
      EXPECT_NEAR(b->door.x_l, PanningWall::Truth(PanningWall::kDoorB, k).x_l, 1.6) << "frame " << k;
    }
    if (k >= 2 && k <= 7) {
      // Frames 6 and 7: no detection of A, which its edges carry, close to the truth.
      ASSERT_NE(a, nullptr) << "frame " << k;
      EXPECT_TRUE(a->tracked) << "frame " << k;
      if (k >= 6) {
        EXPECT_EQ(a->last_update, DoorUpdate::kLines) << "frame " << k;
        const DoorHypothesis truth = PanningWall::Truth(PanningWall::kDoorA, k);
        EXPECT_NEAR(a->door.x_l, truth.x_l, 1.0) << "frame " << k;
        EXPECT_NEAR(a->door.x_r, truth.x_r, 1.0) << "frame " << k;
      }
    }
    if (k == 8) {
      // The third frame without a detection ends A's tracking.
      EXPECT_EQ(a, nullptr);
    }
    if ((k == 9 || k == 10) && revive) {
      // Seen again one frame after its tracking ended: the same door, tracked at once.
      ASSERT_NE(a, nullptr) << "frame " << k;
      EXPECT_TRUE(a->tracked);
      EXPECT_EQ(a->last_update, DoorUpdate::kDetection);
      EXPECT_NEAR(a->door.x_l, PanningWall::Truth(PanningWall::kDoorA, k).x_l, 1.6);
    }
    if ((k == 9 || k == 10) && !revive) {
      // Seen again: a new door, not tracked before T more detections.
      ASSERT_EQ(a, nullptr);
      bool new_a = false;
      for (const TrackedDoor& d : doors) {
        if (std::abs(d.door.x_l - PanningWall::Truth(PanningWall::kDoorA, k).x_l) < 3) {
          new_a = true;
          EXPECT_GT(d.id, id_b);
          EXPECT_FALSE(d.tracked);
        }
      }
      EXPECT_TRUE(new_a) << "frame " << k;
    }
    // The false detection never becomes a tracked door.
    for (const TrackedDoor& d : doors) {
      if (d.id != id_a && d.id != id_b) {
        EXPECT_FALSE(d.tracked) << "door " << d.id << " at frame " << k;
      }
    }
    if (k == 15) {
      // B's last detection was at frame 11; frames 12-14 ended it.
      EXPECT_EQ(b, nullptr);
    }
  }
}

TEST(DoorTrackerTest, ConfirmsKeepsIdentitiesFollowsEdgesAndEnds) { RunPanningWall(/*revive=*/false); }

TEST(DoorTrackerTest, ADoorSeenAgainSoonAfterItsTrackingEndedIsRevived) { RunPanningWall(/*revive=*/true); }

}  // namespace
}  // namespace otsv::doors
