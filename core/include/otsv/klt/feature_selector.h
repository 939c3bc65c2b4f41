#pragma once

// Shi-Tomasi feature selection (Appendix A.2): a pixel is a feature when the smaller
// eigenvalue of its 2x2 gradient matrix G (Eq. A.8) exceeds a threshold (Eq. A.14, with
// the eigenvalues of Eq. A.15), and features keep a minimum distance from each other.
//
// The per-pixel minimum eigenvalue is OpenCV's cv::cornerMinEigenVal (it evaluates
// Eq. A.15 over a box window); the absolute threshold of Eq. (A.14), local-maximum
// suppression and the greedy minimum-distance selection are ours, because
// cv::goodFeaturesToTrack only offers a threshold relative to the image's strongest corner.

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include <string>
#include <vector>

namespace otsv::klt {

struct SelectorOptions {
  // At most this many features, strongest first.
  int max_features = 100;
  // Side of the window over which G is summed (Algorithm A.5 uses 5x5; 7 matches the
  // tracker's window).
  int window_size = 7;
  // Eq. (A.14) threshold on min(lambda1, lambda2) of G divided by the number of window
  // pixels, in (grey level / px)^2: the mean squared gradient along the weaker direction.
  double min_eigenvalue = 20.0;
  // Minimum distance between any two features (Appendix A.2: "5 - 10 pixels usually").
  double min_distance_px = 7.0;
  // Features closer than this to the image border are not selected.
  int border_px = 8;

  bool Check(std::string* error) const;
};

struct SelectedFeature {
  cv::Point2f pt;
  float min_eigenvalue = 0.0f;  // in the units of SelectorOptions::min_eigenvalue
};

// Selects features in an 8-bit grey image. Points in `existing` (features already tracked)
// are respected by the minimum-distance rule, so the result can top up a feature set.
// Pixels where `mask` is zero (when given, CV_8UC1 of the image size) are not selected.
std::vector<SelectedFeature> SelectFeatures(const cv::Mat& gray, const SelectorOptions& options,
                                            const std::vector<cv::Point2f>& existing = {},
                                            const cv::Mat& mask = cv::Mat());

// The same with a rectangular mask: only pixels inside `area` (clipped to the image) are
// selected, and no mask image is built (BSFS selects inside the person's box every frame).
std::vector<SelectedFeature> SelectFeaturesInRect(const cv::Mat& gray, const SelectorOptions& options,
                                                  const std::vector<cv::Point2f>& existing, const cv::Rect& area);

}  // namespace otsv::klt
