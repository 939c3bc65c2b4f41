#pragma once

// Efficient graph-based segmentation (Felzenszwalb and Huttenlocher, IJCV 59(2), 2004), the
// segmentation the kick-plate cue g6 of Sec. 5.3 uses (Eq. 5.14). The algorithm is that of
// OpenCV's cv::ximgproc::segmentation::GraphSegmentation, and its options mean the same:
// the image smoothed by a Gaussian of sigma, a 4-connected grid graph (OpenCV's; the paper
// also uses 8-connected ones) weighted by the Euclidean colour difference of neighbours,
// edges taken in non-decreasing weight, two regions joined when the edge is no heavier than
// either region's largest internal edge plus k / size, then regions smaller than min_size
// joined to a neighbour in the same edge order. Ours because OpenCV's costs 28 ms on a
// 320x240 image here, half of a door detection: it sorts each of the 150k edges twice over
// (once per direction) by comparison, where a radix sort on the weights' bits takes them in
// the same order in linear time. Equal weights may be taken in another order, and our
// weights are summed in float where OpenCV's pass through double, so near-equal ones could
// swap; on the door database and the test's images the labels are the same pixel for pixel
// (GraphSegmentationTest, README "Door detection").

#include <opencv2/core/mat.hpp>

#include <string>

namespace otsv::image {

struct GraphSegmentationOptions {
  double sigma = 0.5;  // of the Gaussian smoothing, px; 0: none
  double k = 200.0;    // the scale of observation: larger k, larger regions
  int min_size = 20;   // px; smaller regions are joined to a neighbour

  bool Check(std::string* error) const;
};

// Labels of an 8-bit 1- or 3-channel image: CV_32S, 0 .. regions - 1 in raster order of
// each region's first pixel. Throws std::invalid_argument for bad options or an image of
// another type, or an empty one.
cv::Mat SegmentGraph(const cv::Mat& image, const GraphSegmentationOptions& options, int* regions = nullptr);

}  // namespace otsv::image
