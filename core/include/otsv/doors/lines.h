#pragma once

// Line detection of Appendix B of the dissertation (Algorithm LineDetection): Canny edges
// (OpenCV), edge labelling split at junctions with isolated edges and spurs removed, the
// modified Douglas-Peucker split whose tolerance d_allowed is the half-sigmoid of
// Eq. (B.1), line merging; then the door-candidate filter of App. B (merge vertical lines
// across small gaps, keep near-vertical lines that extend above the vanishing point, drop
// short ones).

#include <opencv2/core/mat.hpp>

#include <Eigen/Core>

#include <string>
#include <vector>

namespace otsv::doors {

struct LineSegment {
  Eigen::Vector2d p0{0, 0};  // pixel centres at integers
  Eigen::Vector2d p1{0, 0};

  double Length() const { return (p1 - p0).norm(); }
  // Angle from the image's vertical axis in [0, 90] degrees.
  double DegreesFromVertical() const;
  // The homogeneous line a x + b y + c = 0 with a^2 + b^2 = 1.
  Eigen::Vector3d Homogeneous() const;
  // Perpendicular distance of p to the infinite line.
  double DistanceToLine(const Eigen::Vector2d& p) const;
  // For a non-horizontal segment: x at row y on its infinite line (extrapolated).
  double XAtRow(double y) const;
  // For a non-vertical segment: y at column x on its infinite line (extrapolated).
  double YAtColumn(double x) const;
  double TopY() const { return std::min(p0.y(), p1.y()); }
  double BottomY() const { return std::max(p0.y(), p1.y()); }
  double MeanX() const { return 0.5 * (p0.x() + p1.x()); }
};

struct LineDetectorOptions {
  // Canny (OpenCV) on the grey image smoothed by a Gaussian of canny_blur_sigma.
  double canny_low = 40.0;
  double canny_high = 100.0;
  double canny_blur_sigma = 1.0;
  // Step 1(b): labelled edges shorter than this (pixels) are removed; they are the
  // isolated edges and, since edges are split at junctions, the spurs.
  int min_edge_length_px = 10;
  // Eq. (B.1): d_allowed(s) = delta (beta - e^-|s|) / (beta + e^-|s|), |s| in pixels.
  double delta = 2.0;
  double beta = 10.0;
  // Step 3: merge two segments when their directions differ by at most this, an end of
  // one lies within merge_gap_px of an end of the other, and each end lies within
  // merge_offset_px of the other's line.
  double merge_angle_deg = 3.0;
  double merge_gap_px = 4.0;
  double merge_offset_px = 1.5;
  // Segments shorter than this are not returned.
  double min_segment_length_px = 6.0;

  bool Check(std::string* error) const;
};

// d_allowed of Eq. (B.1).
double DAllowed(double length_px, double delta, double beta);

// Step 2: the indices into `chain` (first and last always included) at which the
// modified Douglas-Peucker algorithm splits an ordered edge chain.
std::vector<int> SplitDouglasPeucker(const std::vector<Eigen::Vector2d>& chain, double delta, double beta);

// Step 1: ordered edge chains of 8-connected edge pixels of `edges` (CV_8U, non-zero =
// edge), split at junctions (pixels whose 8-neighbourhood crosses from background to edge
// more than twice); chains shorter than min_length_px are dropped.
std::vector<std::vector<Eigen::Vector2d>> LabelEdges(const cv::Mat& edges, int min_length_px);

// Step 3: merges segments until no pair passes the test.
std::vector<LineSegment> MergeSegments(std::vector<LineSegment> segments, double angle_deg, double gap_px,
                                       double offset_px);

// Algorithm LineDetection on a grey image (CV_8UC1), or on a BGR one (CV_8UC3: Canny's
// gradient per pixel from the channel where it is largest). Throws InputError when the
// image is empty, of another type, or smaller than 32x24 pixels.
std::vector<LineSegment> DetectLines(const cv::Mat& image, const LineDetectorOptions& options = {});

struct DoorLineOptions {
  double max_degrees_from_vertical = 5.0;
  // Vertical lines whose x differ by at most merge_dx_px and whose gap is at most
  // merge_gap_px (hinges, knobs) are joined.
  double merge_dx_px = 2.5;
  double merge_gap_px = 14.0;
  // A candidate's top must lie at least this far above the vanishing point's row.
  double above_vanishing_px = 2.0;
  // Drop candidates shorter than this fraction of the image height.
  double min_length_frac = 0.12;
};

// The door-candidate filter of App. B: near-vertical lines, merged across small gaps,
// reaching above `vanishing_row` (the row of the vanishing point: the horizon for a camera
// whose image plane is perpendicular to the floor), long enough. Sorted by x.
std::vector<LineSegment> DoorCandidateLines(const std::vector<LineSegment>& lines, double vanishing_row,
                                            int image_height, const DoorLineOptions& options = {});

}  // namespace otsv::doors
