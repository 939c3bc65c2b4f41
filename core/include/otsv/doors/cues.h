#pragma once

// The cues of Sec. 5.2 (prior: f1, f2) and Sec. 5.3 (data: g1..g9) of the dissertation,
// each normalised to [0, 1], evaluated for a door hypothesis on a DoorScene: the per-image
// work (lines, gradients, colour bins, Felzenszwalb segmentation, vanishing point,
// wall-floor boundary) done once, so that the detectors' many evaluations stay cheap.

#include <opencv2/core/mat.hpp>

#include <Eigen/Core>

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "otsv/doors/door_model.h"
#include "otsv/doors/lines.h"

namespace otsv::doors {

// The camera's floor calibration (Sec. 5.2): a homography from the floor plane (metres)
// to the image, from four image points of a sheet of known size (geometry::HomographyDlt),
// and the camera's height. Without it the uncalibrated variants of f1 and f2 are used.
struct FloorCalibration {
  Eigen::Matrix3d image_from_floor = Eigen::Matrix3d::Identity();
  double camera_height_m = 0.30;
};

// Number of HSV bins of the colour histogram, N_col = 8^3 (Sec. 5.3.3).
inline constexpr int kColorBins = 512;
using ColorHistogram = std::array<float, kColorBins>;

struct CueOptions {
  // f1, Eq. (5.5): expected door width and spread (measured real doors, Sec. 5.2).
  double w_hat_m = 0.96;
  double sigma_w_m = 0.08;
  // f2, Eq. (5.6): rho_hat = 3.0 at a camera 0.32 m above the floor (Sec. 5.2), i.e. about
  // w_hat over the camera height; <= 0: w_hat_m / camera_height_m of the calibration.
  double rho_hat = 0.0;
  double sigma_rho = 0.2;
  // Uncalibrated variant: rho_hat when no calibration is given (3.0 as in the text).
  double rho_hat_uncalibrated = 3.0;
  // g1, Eq. (5.9): see cues.cc for why the sum is normalised; grey levels per pixel.
  double gradient_scale = 12.0;
  // g2, g3, Eq. (5.10)-(5.11): sigma_t = sigma_b = 5 px.
  double sigma_t_px = 5.0;
  double sigma_b_px = 5.0;
  // g5, Eq. (5.13): N_tex x M_tex = 16 x 8 bins, magnitudes up to texture_max_gradient.
  double texture_max_gradient = 48.0;
  // g6: Felzenszwalb segmentation [31] parameters (image/graph_segmentation.h: the
  // algorithm of OpenCV ximgproc, in linear time).
  double felzenszwalb_sigma = 0.5;
  float felzenszwalb_k = 200.0f;
  int felzenszwalb_min_size = 20;
  // g8, Eq. (5.17)-(5.18): w_u_hat = width / 4, sigma_u = 2 px, recession 2 px with
  // sigma_r = width / 4 (the text's values).
  double sigma_u_px = 2.0;
  double recession_px = 2.0;
  // g9, Eq. (5.20): half height of the vertical profile, how far from its centre the
  // extremum may be, and how far it must stand from the profile's ends (grey levels).
  int gap_profile_half_px = 6;
  int gap_centre_tolerance_px = 3;
  double gap_min_contrast = 10.0;
  // Lines and the door-candidate filter (App. B).
  LineDetectorOptions lines;
  // Ours: Canny on the colour image instead of the grey one (OpenCV's Canny then takes,
  // per pixel, the channel of the largest gradient), so that door edges that differ from
  // the wall in colour more than in brightness (a red door on red brick) become lines. It
  // finds more doors' edges and more false ones: with the verifier's ranking
  // (DoorConfidence::kVerify) it finds more doors at every false-positive rate, ranked by
  // E fewer at low rates (README, "Door detection"); hence off by default.
  bool colour_edges = false;
  DoorLineOptions door_lines;
};

// One region of the Felzenszwalb segmentation.
struct Region {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // inclusive pixel bounds
  double cx = 0, cy = 0;               // centroid
  int area = 0;
};

// The per-image state the cues read.
struct DoorScene {
  int width = 0, height = 0;
  cv::Mat gray;          // CV_8UC1
  cv::Mat gx, gy;        // CV_32F, 3-tap Gaussian derivative, sigma 1 px (Sec. 5.3.1)
  cv::Mat color_bin;     // CV_16U, HSV bin index 0..511 (8 x 8 x 8)
  cv::Mat gx_column_sum; // CV_32F (height + 1) x width: column prefix sums of |dI/dx|
  cv::Mat texture_bin;   // CV_8U, gradient magnitude x phase bin 0..127 (16 x 8)
  cv::Mat region_label;  // CV_32S, Felzenszwalb regions
  std::vector<Region> regions;
  std::vector<LineSegment> lines;       // App. B
  std::vector<LineSegment> candidates;  // door-candidate vertical lines (App. B filter)
  std::vector<LineSegment> verticals;   // all near-vertical lines (concavity)
  std::vector<LineSegment> horizontals; // within 30 degrees of horizontal
  std::vector<LineSegment> lintel_lines; // within 20 degrees of horizontal, above the horizon (g2)
  std::vector<Eigen::Vector3d> horizontals_homogeneous;  // LineSegment::Homogeneous of each
  std::vector<LineSegment> floor_lines; // the wall-floor boundary L_f (one or two pieces)
  // Per column: y of L_f (NaN where unknown) and of the topmost horizontal line L_t above
  // the horizon (0 where there is none: the lintel is occluded, Eq. 5.28).
  std::vector<double> floor_y, top_y;
  // Vanishing point of the non-vertical lines (Eq. 5.15 over the whole image); horizon row.
  std::optional<Eigen::Vector2d> vanishing_point;
  double horizon_row = 0;
  std::optional<FloorCalibration> calibration;
  Eigen::Matrix3d floor_from_image = Eigen::Matrix3d::Identity();
  std::optional<ColorHistogram> wall_model;  // Sec. 5.6; null: the door's flanks
  CueOptions options;
};

// Builds the scene of a BGR (CV_8UC3) or grey image. With a calibration, the horizon is
// the image of the line at infinity of the floor; without, the row of the vanishing point
// (the image centre when there is none). Throws InputError for an empty image, a wrong
// type or one smaller than 32x24.
DoorScene BuildDoorScene(const cv::Mat& image, const std::optional<FloorCalibration>& calibration,
                         const CueOptions& options = {});

// Evaluates every cue of `d` (x_l < x_r required; else all cues are 0).
CueVector ComputeCues(const DoorScene& scene, const DoorHypothesis& d);

// The normalised HSV histogram of the pixels between the hypothesis' edges.
ColorHistogram DoorColorHistogram(const DoorScene& scene, const DoorHypothesis& d);

}  // namespace otsv::doors
