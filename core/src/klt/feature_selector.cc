#include "otsv/klt/feature_selector.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace otsv::klt {
namespace {

// cv::cornerMinEigenVal with a 3x3 Sobel on an 8-bit image scales the derivatives by
// 1 / (4 * window * 255); a Sobel response is 8x the central-difference slope, so its value
// is 4 / 255^2 times the minimum eigenvalue of the window-mean gradient matrix in
// (grey / px)^2 (checked by feature_selector_test on a ramp).
constexpr double kOpenCvEigenScale = 4.0 / (255.0 * 255.0);

// Grid of accepted points for the minimum-distance test in O(1) per candidate.
class PointGrid {
 public:
  PointGrid(cv::Size size, double cell) : cell_(std::max(cell, 1.0)) {
    cols_ = static_cast<int>(std::ceil(size.width / cell_)) + 1;
    rows_ = static_cast<int>(std::ceil(size.height / cell_)) + 1;
    cells_.resize(static_cast<std::size_t>(cols_ * rows_));
  }

  void Add(cv::Point2f p) {
    const int cx = Cx(p.x), cy = Cy(p.y);
    if (cx < 0 || cy < 0 || cx >= cols_ || cy >= rows_) return;  // outside: cannot conflict
    cells_[static_cast<std::size_t>(cy * cols_ + cx)].push_back(p);
  }

  bool HasNeighbourWithin(cv::Point2f p, double dist) const {
    const int cx = Cx(p.x), cy = Cy(p.y);
    const double d2 = dist * dist;
    for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, rows_ - 1); ++y) {
      for (int x = std::max(cx - 1, 0); x <= std::min(cx + 1, cols_ - 1); ++x) {
        for (const cv::Point2f& q : cells_[static_cast<std::size_t>(y * cols_ + x)]) {
          const double dx = q.x - p.x, dy = q.y - p.y;
          if (dx * dx + dy * dy < d2) return true;
        }
      }
    }
    return false;
  }

 private:
  int Cx(float x) const { return static_cast<int>(std::floor(x / cell_)); }
  int Cy(float y) const { return static_cast<int>(std::floor(y / cell_)); }
  double cell_;
  int cols_ = 0, rows_ = 0;
  std::vector<std::vector<cv::Point2f>> cells_;
};

}  // namespace

bool SelectorOptions::Check(std::string* error) const {
  auto fail = [&](const char* what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (max_features <= 0) return fail("max_features must be positive");
  if (window_size < 3 || window_size % 2 == 0) return fail("window_size must be odd and >= 3");
  if (!(min_eigenvalue >= 0.0)) return fail("min_eigenvalue must be >= 0");
  if (!(min_distance_px >= 0.0)) return fail("min_distance_px must be >= 0");
  if (border_px < 0) return fail("border_px must be >= 0");
  return true;
}

namespace {

// Candidates inside `area` (the image, a rectangle, or a mask's bounding box) and, with a
// mask, where it is non-zero.
std::vector<SelectedFeature> SelectInArea(const cv::Mat& gray, const SelectorOptions& options,
                                          const std::vector<cv::Point2f>& existing, const cv::Rect& area,
                                          const cv::Mat& mask) {
  // Candidates lie inside the border and inside the area.
  const int b = std::max(options.border_px, options.window_size / 2);
  const cv::Rect image(0, 0, gray.cols, gray.rows);
  const cv::Rect inner = area & cv::Rect(b, b, gray.cols - 2 * b, gray.rows - 2 * b);
  if (inner.width <= 0 || inner.height <= 0) return {};
  // Ours, for speed: G is computed only over `inner` plus a margin, not the whole image (a
  // person's box is a small part of it). Inside the margin every value is the same as
  // over the whole image: the Sobel reads the pixels beyond the region (OpenCV filters a
  // submatrix with its parent's pixels unless told BORDER_ISOLATED), the window sum reaches
  // window / 2 further and the 3x3 maximum one more; at the image's own edges the border
  // is replicated exactly as for the whole image.
  const int margin = options.window_size / 2 + 2;
  const cv::Rect roi = cv::Rect(inner.x - margin, inner.y - margin, inner.width + 2 * margin,
                                inner.height + 2 * margin) & image;
  cv::Mat eig;
  // Eq. (A.8) summed over the window and Eq. (A.15)'s smaller eigenvalue, per pixel.
  cv::cornerMinEigenVal(gray(roi), eig, options.window_size, 3, cv::BORDER_REPLICATE);

  // Local maxima over 3x3 so that one corner gives one candidate.
  cv::Mat dilated;
  cv::dilate(eig, dilated, cv::Mat());
  const float threshold = static_cast<float>(options.min_eigenvalue * kOpenCvEigenScale);

  struct Candidate {
    float eig;
    int x, y;
  };
  std::vector<Candidate> candidates;
  for (int y = inner.y; y < inner.y + inner.height; ++y) {
    const float* e = eig.ptr<float>(y - roi.y);
    const float* d = dilated.ptr<float>(y - roi.y);
    const unsigned char* m = mask.empty() ? nullptr : mask.ptr<unsigned char>(y);
    for (int x = inner.x; x < inner.x + inner.width; ++x) {
      // Eq. (A.14): both eigenvalues above the threshold.
      const float v = e[x - roi.x];
      if (v > threshold && v >= d[x - roi.x] && (m == nullptr || m[x] != 0)) {
        candidates.push_back({v, x, y});
      }
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    if (a.eig != b.eig) return a.eig > b.eig;
    return a.y != b.y ? a.y < b.y : a.x < b.x;  // deterministic order for ties
  });

  PointGrid grid(gray.size(), options.min_distance_px);
  for (const cv::Point2f& p : existing) grid.Add(p);
  std::vector<SelectedFeature> selected;
  selected.reserve(static_cast<std::size_t>(options.max_features));
  for (const Candidate& c : candidates) {
    if (static_cast<int>(selected.size()) >= options.max_features) break;
    const cv::Point2f p(static_cast<float>(c.x), static_cast<float>(c.y));
    if (options.min_distance_px > 0 && grid.HasNeighbourWithin(p, options.min_distance_px)) {
      continue;
    }
    grid.Add(p);
    selected.push_back({p, static_cast<float>(c.eig / kOpenCvEigenScale)});
  }
  return selected;
}

}  // namespace

std::vector<SelectedFeature> SelectFeatures(const cv::Mat& gray, const SelectorOptions& options,
                                            const std::vector<cv::Point2f>& existing,
                                            const cv::Mat& mask) {
  CV_Assert(gray.type() == CV_8UC1);
  CV_Assert(mask.empty() || (mask.type() == CV_8UC1 && mask.size() == gray.size()));
  const cv::Rect area = mask.empty() ? cv::Rect(0, 0, gray.cols, gray.rows) : cv::boundingRect(mask);
  return SelectInArea(gray, options, existing, area, mask);
}

std::vector<SelectedFeature> SelectFeaturesInRect(const cv::Mat& gray, const SelectorOptions& options,
                                                  const std::vector<cv::Point2f>& existing, const cv::Rect& area) {
  CV_Assert(gray.type() == CV_8UC1);
  return SelectInArea(gray, options, existing, area & cv::Rect(0, 0, gray.cols, gray.rows), cv::Mat());
}

}  // namespace otsv::klt
