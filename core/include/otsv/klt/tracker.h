#pragma once

// The illumination-robust pyramidal KLT tracker of Sec. 3.2 and Appendix A.
//
// For each feature at p in image I the tracker finds its position p + d in image J by
// minimising the symmetric residue of Sec. 3.2,
//     sum_W [ I(x - d/2) - (alpha J(x + d/2) + beta) ]^2,
// with the window W around the midpoint, so the I-window stays at p and the J-window sits
// at p + d. Each Newton step solves Z delta = e with g = 1/2 d[I + alpha J]/dx,
// Z = sum g g^T and e = sum g [I - (alpha J + beta)]. The gain alpha and bias beta are
// re-estimated per window at every step from E(I) = alpha E(J) + beta and
// E(I^2) = alpha^2 E(J^2). Coarse to fine over the pyramid of Eq. (A.22), d doubling from
// level to level (Eq. A.23), bilinear interpolation (Eq. A.13), iterations until the step
// is below an accuracy threshold. (One addition of ours, measured in `otsv bench klt`: at
// the coarsest level alpha and beta are first held at neighbourhood values until the
// position has converged, see tracker.cc.) A converged feature is then checked with the affine
// dissimilarity of Shi and Tomasi (Eq. A.18-A.21) and declared lost when the residue
// stays high.
//
// This is written out rather than wrapping cv::calcOpticalFlowPyrLK because OpenCV's
// tracker has no gain/bias model, is not symmetric, and has no affine dissimilarity check.

#include <opencv2/core/types.hpp>

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "otsv/image/pyramid.h"

namespace otsv::klt {

enum class TrackStatus : std::uint8_t {
  kTracked = 0,
  kOutOfImage,       // the window left the image at the finest level
  kSmallEigenvalue,  // Z became too weak to solve (Eq. A.14 at tracking time)
  kNoConvergence,    // the finest level ran out of iterations above the accuracy threshold
  kHighResidue,      // affine dissimilarity (Eq. A.18) above max_residue
};
std::string_view ToString(TrackStatus status);

// How alpha and beta are obtained per window.
enum class GainModel : std::uint8_t {
  kNone,          // alpha = 1, beta = 0: the unmodified (constant brightness) tracker
  kDissertation,  // Sec. 3.2 as written: E(I) = a E(J) + b, E(I^2) = a^2 E(J^2)
  kMeanStd,       // variant: alpha = std(I) / std(J), beta = E(I) - alpha E(J), exact for
                  // J' = a J + b; measured against kDissertation by `otsv bench klt`
};
std::string_view ToString(GainModel model);

struct TrackerOptions {
  // Side of the square tracking window in pixels (odd). 7 matches the settings the
  // benchmark gives OpenCV.
  int window_size = 7;
  // L_m of Appendix A.4: number of levels above the base image.
  int pyramid_levels = 3;
  // K_max and the accuracy threshold of Algorithm A.5 (the same as OpenCV's defaults).
  int max_iterations = 30;
  double epsilon_px = 0.01;
  // Sec. 3.2 lighting model.
  GainModel gain_model = GainModel::kDissertation;
  // A step is only solved while min eigenvalue(Z) / |W| exceeds this, in (grey / px)^2.
  double min_eigenvalue = 1.0;
  // Appendix A.3: affine dissimilarity check at the finest level.
  bool affine_check = true;
  int affine_window_size = 9;
  int affine_iterations = 5;
  // Mean absolute residue (grey levels, in I's scale, after the gain/bias model) above
  // which a feature is declared lost.
  double max_residue = 12.0;

  bool Check(std::string* error) const;
};

struct TrackResult {
  cv::Point2f pt;                        // position in J (valid when tracked)
  TrackStatus status = TrackStatus::kTracked;
  float residue = 0.0f;                  // affine residue, grey levels (0 when unchecked)
  float gain = 1.0f;                     // alpha of the tracking window (Sec. 3.2)
  float bias = 0.0f;                     // beta of the tracking window
  std::uint8_t iterations = 0;           // iterations at the finest level
};

class Tracker {
 public:
  explicit Tracker(const TrackerOptions& options);

  // Tracks `prev_pts` from pyramid `prev` (I) to `next` (J); results[i] belongs to
  // prev_pts[i]. When `initial_guess` is non-empty it holds a predicted position in J for
  // every point. Both pyramids need at least options.pyramid_levels + 1 levels.
  // Does not allocate once the first call has sized its buffers.
  void Track(const image::Pyramid& prev, const image::Pyramid& next,
             std::span<const cv::Point2f> prev_pts, std::span<TrackResult> results,
             std::span<const cv::Point2f> initial_guess = {});

  const TrackerOptions& options() const { return options_; }

 private:
  // kW > 0: the window side fixed at compile time (the default 7); 0: options_.window_size.
  template <int kW>
  TrackResult TrackOne(const image::Pyramid& prev, const image::Pyramid& next, cv::Point2f p,
                       cv::Point2f guess);
  float AffineResidue(const cv::Mat& I, const cv::Mat& J, cv::Point2f p_i, cv::Point2f p_j);

  TrackerOptions options_;
  // Per-window buffers, sized once in the constructor.
  std::vector<float> i_patch_, j_patch_, i_gx_, i_gy_, j_gx_, j_gy_;
};

}  // namespace otsv::klt
