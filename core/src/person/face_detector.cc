#include "otsv/person/face_detector.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include <system_error>

#include "otsv/base/error.h"

namespace otsv::person {

std::filesystem::path DefaultFaceCascadePath() {
  return "/usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml";
}

bool FaceDetectorOptions::Check(std::string* error) const {
  auto fail = [&](const char* m) {
    if (error) *error = m;
    return false;
  };
  if (cascade_path.empty()) return fail("the face cascade path is empty");
  if (!(scale_factor > 1.0)) return fail("face scale_factor must be > 1");
  if (min_neighbors < 0 || min_size_px < 1) return fail("face min_neighbors >= 0 and min_size_px >= 1 required");
  if (!(body_width_faces > 0) || !(body_height_faces > 0)) return fail("body box factors must be > 0");
  return true;
}

struct FaceDetector::Impl {
  cv::CascadeClassifier cascade;
  std::vector<cv::Rect> faces;
};

FaceDetector::FaceDetector(const FaceDetectorOptions& options) : options_(options), impl_(std::make_unique<Impl>()) {
  std::string error;
  if (!options_.Check(&error)) throw InputError("face detector: " + error);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(options_.cascade_path, ec)) {
    throw InputError(options_.cascade_path, "face cascade not found (Debian package opencv-data)");
  }
  bool loaded = false;
  try {
    loaded = impl_->cascade.load(options_.cascade_path.string());
  } catch (const cv::Exception&) {
    loaded = false;
  }
  if (!loaded || impl_->cascade.empty()) throw InputError(options_.cascade_path, "not a readable Haar cascade");
}

FaceDetector::~FaceDetector() = default;
FaceDetector::FaceDetector(FaceDetector&&) noexcept = default;
FaceDetector& FaceDetector::operator=(FaceDetector&&) noexcept = default;

std::vector<cv::Rect> FaceDetector::Detect(const cv::Mat& gray) {
  return Detect(gray, cv::Rect(0, 0, gray.cols, gray.rows));
}

std::vector<cv::Rect> FaceDetector::Detect(const cv::Mat& gray, const cv::Rect& region) {
  impl_->faces.clear();
  const cv::Rect r = region & cv::Rect(0, 0, gray.cols, gray.rows);
  if (r.width < options_.min_size_px || r.height < options_.min_size_px) return {};
  impl_->cascade.detectMultiScale(gray(r), impl_->faces, options_.scale_factor, options_.min_neighbors, 0,
                                  cv::Size(options_.min_size_px, options_.min_size_px));
  for (cv::Rect& f : impl_->faces) f += r.tl();
  return impl_->faces;
}

cv::Rect2d FaceDetector::BodyBox(const cv::Rect& face, const cv::Size& size) const {
  const double w = options_.body_width_faces * face.width;
  const double h = options_.body_height_faces * face.height;
  const cv::Rect2d body(face.x + 0.5 * face.width - 0.5 * w, face.y + face.height, w, h);
  return body & cv::Rect2d(0, 0, size.width, size.height);
}

}  // namespace otsv::person
