#pragma once

// The Viola-Jones frontal face detector of Sec. 4.3 (OpenCV's CascadeClassifier with a
// Haar cascade from Debian's opencv-data), used to initialise the person's disparity and
// to prune features outside a body box just below the face.

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace otsv::person {

// /usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml (opencv-data).
std::filesystem::path DefaultFaceCascadePath();

struct FaceDetectorOptions {
  std::filesystem::path cascade_path = DefaultFaceCascadePath();
  double scale_factor = 1.1;
  int min_neighbors = 3;
  int min_size_px = 16;
  // The body box below a face (Sec. 4.3): this many face widths wide, centred on the face,
  // and this many face heights tall, from the face's bottom edge.
  double body_width_faces = 4.0;
  double body_height_faces = 7.0;

  bool Check(std::string* error) const;
};

class FaceDetector {
 public:
  // Throws InputError naming the path when it is empty, missing or not a cascade.
  explicit FaceDetector(const FaceDetectorOptions& options);
  ~FaceDetector();
  FaceDetector(FaceDetector&&) noexcept;
  FaceDetector& operator=(FaceDetector&&) noexcept;

  // Faces in an 8-bit grey image.
  std::vector<cv::Rect> Detect(const cv::Mat& gray);
  // Faces that lie inside `region` of the image (clipped to it), in image coordinates. The
  // cascade scans only the region: far cheaper than the whole image for a tracked person.
  std::vector<cv::Rect> Detect(const cv::Mat& gray, const cv::Rect& region);
  // The body box below `face`, clipped to an image of `size`.
  cv::Rect2d BodyBox(const cv::Rect& face, const cv::Size& size) const;

 private:
  struct Impl;
  FaceDetectorOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace otsv::person
