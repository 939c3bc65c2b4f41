#pragma once

// The motion model of Sec. 4.3: a 4x4 affine transformation H of feature coordinates
// f = (x, y, d) (image position and horizontal disparity) between two frames,
//     [f_t; 1] = H [f_{t+1}; 1]                                   (Eq. 4.1)
//     H = F_t F_{t+1}^T [F_{t+1} F_{t+1}^T]^{-1}                   (Eq. 4.2)
// with F the 4 x N matrices of homogeneous features (Eq. 4.3), and the inlier test
//     || H f_{t+1} - f_t || <= epsilon_h                           (Eq. 4.4).
// RANSAC (Sec. 4.3, after Fischler and Bolles) draws groups of at least five features,
// well spaced in the image, and keeps the H with the most inliers.
//
// This small helper lives in core/person (not core/geometry) so that the person area
// depends only on the lower core areas that exist today.

#include <Eigen/Core>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace otsv::person {

// One feature seen in two frames: f_t = (x, y, d) at time t and f_{t+1} at time t + 1.
struct FeatureMotion {
  Eigen::Vector3d prev;  // f_t
  Eigen::Vector3d cur;   // f_{t+1}
};

// H of Eq. (4.1), only its top 3x4 block (the last row is [0 0 0 1]).
using Affine3 = Eigen::Matrix<double, 3, 4>;

// Eq. (4.2) over the given motions, least squares with a ridge of `ridge` (px^2) pulling
// the linear part towards the identity (0: Eq. 4.2 as printed; where F_{t+1} F_{t+1}^T is
// singular, the minimum-norm solution). Needs >= 1 motion.
Affine3 FitAffine3(std::span<const FeatureMotion> motions, std::span<const int> indices, double ridge = 0.0);

// || H f_{t+1} - f_t || of Eq. (4.4).
double AffineResidual(const Affine3& h, const FeatureMotion& m);

struct RansacOptions {
  int sample_size = 5;            // "at least five features" (Sec. 4.3)
  int iterations = 60;            // "repeated several times"
  double epsilon_h = 1.5;         // Eq. (4.4)
  double min_sample_spacing_px = 12.0;  // "a minimum distance ... well spaced"
  // Refit H on the best sample's inliers once (ours: lowers the noise of a 5-point fit).
  bool refit = true;
  // Ours: when > 0, every sample lies within this distance of its first feature (image
  // plane). Step 3 of Sec. 4.3 uses it: an independently moving object is compact, and an
  // affine H drawn across two movers can fit parts of both.
  double max_sample_radius_px = 0.0;
  // Ours: FitAffine3's ridge for the fits (px^2); see FitAffine3.
  double ridge = 1.0;
  std::uint32_t seed = 1;         // the same input gives the same result

  bool Check(std::string* error) const;
};

struct RansacResult {
  bool found = false;
  Affine3 h = Affine3::Zero();
  std::vector<int> inliers;  // indices into the candidates' motions
};

// RANSAC over motions[candidates]: the motion with the most inliers among the candidates.
// found is false when fewer than sample_size candidates are given or no well-spaced
// sample could be drawn.
RansacResult RansacAffine3(std::span<const FeatureMotion> motions, std::span<const int> candidates,
                           const RansacOptions& options);

}  // namespace otsv::person
