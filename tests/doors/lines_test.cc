#include "otsv/doors/lines.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "otsv/base/error.h"
#include "otsv/doors/cues.h"

namespace otsv::doors {
namespace {

std::vector<Eigen::Vector2d> Polyline(const std::vector<Eigen::Vector2d>& corners) {
  std::vector<Eigen::Vector2d> chain;
  for (std::size_t k = 0; k + 1 < corners.size(); ++k) {
    const Eigen::Vector2d d = corners[k + 1] - corners[k];
    const int n = static_cast<int>(std::round(d.lpNorm<Eigen::Infinity>()));
    for (int i = 0; i < n; ++i) chain.push_back(corners[k] + d * (static_cast<double>(i) / n));
  }
  chain.push_back(corners.back());
  return chain;
}

TEST(DAllowed, IsTheHalfSigmoidOfEqB1) {
  EXPECT_NEAR(DAllowed(0, 2, 10), 2.0 * 9.0 / 11.0, 1e-12);
  EXPECT_NEAR(DAllowed(100, 2, 10), 2.0, 1e-9);
  EXPECT_LT(DAllowed(1, 2, 10), DAllowed(2, 2, 10));
}

TEST(SplitDouglasPeucker, SplitsAnLAtItsCorner) {
  const auto chain = Polyline({{10, 10}, {40, 10}, {40, 40}});
  const auto splits = SplitDouglasPeucker(chain, 2, 10);
  ASSERT_EQ(splits.size(), 3u);
  EXPECT_EQ(splits[0], 0);
  EXPECT_EQ(splits[1], 30);  // the corner (40, 10)
  EXPECT_EQ(splits[2], static_cast<int>(chain.size()) - 1);
}

TEST(SplitDouglasPeucker, KeepsAStraightEdgeWhole) {
  const auto chain = Polyline({{0, 0}, {100, 1}});  // one pixel of slope over 100
  EXPECT_EQ(SplitDouglasPeucker(chain, 2, 10).size(), 2u);
}

TEST(SplitDouglasPeucker, FindsAShallowRecessionAsItsOwnSegment) {
  // Fig. B.3: a wall-floor line with the door's bottom recessed 5 px above it.
  const auto chain = Polyline({{0, 100}, {60, 100}, {60, 95}, {120, 95}, {120, 100}, {180, 100}});
  const auto splits = SplitDouglasPeucker(chain, 2, 10);
  // The recession's ends are split points (within a pixel of x = 60 and x = 120).
  bool left = false, right = false;
  for (int s : splits) {
    left |= std::abs(chain[s].x() - 60) <= 1 && chain[s].y() <= 100;
    right |= std::abs(chain[s].x() - 120) <= 1;
  }
  EXPECT_TRUE(left);
  EXPECT_TRUE(right);
  EXPECT_GE(splits.size(), 5u);
}

TEST(MergeSegments, JoinsCollinearPiecesAcrossASmallGapOnly) {
  std::vector<LineSegment> s = {{{0, 50}, {40, 50}}, {{43, 50}, {90, 50.5}}, {{0, 80}, {40, 80}}, {{60, 80}, {90, 80}}};
  const auto merged = MergeSegments(s, 3, 4, 1.5);
  ASSERT_EQ(merged.size(), 3u);
  EXPECT_NEAR(merged[0].Length(), 90.0, 0.1);
  // Not parallel: not merged.
  std::vector<LineSegment> t = {{{0, 0}, {40, 0}}, {{41, 0}, {80, 10}}};
  EXPECT_EQ(MergeSegments(t, 3, 4, 1.5).size(), 2u);
}

TEST(DetectLines, FindsTheSidesOfARectangle) {
  cv::Mat img(240, 320, CV_8UC1, cv::Scalar(200));
  cv::rectangle(img, cv::Rect(100, 30, 90, 150), cv::Scalar(60), cv::FILLED);  // x 100..189, y 30..179
  const auto lines = DetectLines(img);
  auto has = [&](double x0, double y0, double x1, double y1) {
    for (const auto& l : lines) {
      const bool fwd = (l.p0 - Eigen::Vector2d(x0, y0)).norm() < 3 && (l.p1 - Eigen::Vector2d(x1, y1)).norm() < 3;
      const bool rev = (l.p1 - Eigen::Vector2d(x0, y0)).norm() < 3 && (l.p0 - Eigen::Vector2d(x1, y1)).norm() < 3;
      if (fwd || rev) return true;
    }
    return false;
  };
  // Canny puts the edges on either side of the step, within a pixel.
  int verticals = 0;
  for (const auto& l : lines) {
    if (l.DegreesFromVertical() < 1 && l.Length() > 130) {
      ++verticals;
      EXPECT_TRUE(std::abs(l.MeanX() - 99.5) < 1.2 || std::abs(l.MeanX() - 189.5) < 1.2) << l.MeanX();
    }
  }
  EXPECT_EQ(verticals, 2);
  EXPECT_TRUE(has(100, 30, 189, 30) || has(100, 29.5, 189, 29.5));
}

TEST(DetectLines, RefusesATooSmallOrWrongImage) {
  EXPECT_THROW(DetectLines(cv::Mat(20, 20, CV_8UC1, cv::Scalar(0))), InputError);
  EXPECT_THROW(DetectLines(cv::Mat(240, 320, CV_16UC1, cv::Scalar(0))), InputError);
  EXPECT_THROW(DetectLines(cv::Mat(240, 320, CV_8UC4, cv::Scalar(0))), InputError);
  EXPECT_THROW(DetectLines(cv::Mat()), InputError);
}

// A blue door on a red wall of the same brightness (grey 99.6 and 99.3): no edge in the
// grey image, a strong one in the colour image, which DetectLines takes as it is and
// BuildDoorScene gives it with CueOptions::colour_edges.
TEST(DetectLines, FindsAColourEdgeOfEqualBrightnessOnlyInColour) {
  cv::Mat bgr(240, 320, CV_8UC3, cv::Scalar(40, 60, 200));
  bgr(cv::Rect(160, 0, 160, 240)).setTo(cv::Scalar(200, 115, 30));
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  auto verticals_near = [](const std::vector<LineSegment>& lines, double x) {
    int n = 0;
    for (const auto& l : lines) n += l.DegreesFromVertical() < 1 && l.Length() > 200 && std::abs(l.MeanX() - x) < 1.5;
    return n;
  };
  EXPECT_EQ(verticals_near(DetectLines(grey), 159.5), 0);
  EXPECT_EQ(verticals_near(DetectLines(bgr), 159.5), 1);
  CueOptions colour;
  colour.colour_edges = true;
  EXPECT_EQ(verticals_near(BuildDoorScene(bgr, std::nullopt).lines, 159.5), 0);
  EXPECT_EQ(verticals_near(BuildDoorScene(bgr, std::nullopt, colour).lines, 159.5), 1);
}

TEST(DoorCandidateLines, MergesBrokenEdgesAndKeepsLongOnesAboveTheHorizon) {
  const std::vector<LineSegment> lines = {
      {{50, 10}, {50, 60}},    // top part of an edge broken by a hinge
      {{50.5, 68}, {50.5, 170}},  // its bottom part, an 8 px gap below
      {{120, 130}, {120, 200}},  // entirely below the horizon (a reflection)
      {{200, 100}, {200, 110}},  // short
      {{250, 20}, {290, 180}},   // slanted
      {{300, 15}, {300, 175}}};
  const auto out = DoorCandidateLines(lines, 119.5, 240);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_NEAR(out[0].MeanX(), 50.25, 0.5);
  EXPECT_NEAR(out[0].TopY(), 10, 1e-9);
  EXPECT_NEAR(out[0].BottomY(), 170, 1e-9);
  EXPECT_NEAR(out[1].MeanX(), 300, 1e-9);
}

}  // namespace
}  // namespace otsv::doors
