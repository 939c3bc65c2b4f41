#include "otsv/runner/source.h"

#include <fmt/format.h>
#include <opencv2/videoio.hpp>

#include <cmath>
#include <numbers>
#include <optional>

#include "otsv/base/error.h"
#include "otsv/base/number.h"
#include "otsv/datasets/image_files.h"
#include "otsv/image/image_io.h"

namespace otsv::runner {
namespace fs = std::filesystem;
namespace {

// Paces playback: frame k is due at start + offset_k of the runner's clock.
class Pacer {
 public:
  Pacer(const Clock* clock, bool fast) : clock_(clock), fast_(fast) {}
  void WaitFor(double offset_s) {
    if (fast_) return;
    if (!start_ns_) start_ns_ = clock_->NowNs();
    clock_->SleepUntilNs(*start_ns_ + SecondsToNs(offset_s));
  }

 private:
  const Clock* clock_;
  bool fast_;
  std::optional<std::int64_t> start_ns_;
};

class LoggedRunSource : public Source {
 public:
  LoggedRunSource(const fs::path& dir, bool fast, const Clock* clock)
      : run_(io::ReadLoggedRun(dir)), pacer_(clock, fast) {
    if (run_.frames.empty()) throw InputError(dir / io::kFramesCsvName, "the run holds no frame");
  }

  ReadStatus Read(Frame* frame, std::string* error) override {
    if (next_ >= run_.frames.size()) return ReadStatus::kEnd;
    const std::size_t k = next_++;
    const io::FrameRecord& r = run_.frames[k];
    const double t_s = static_cast<double>(r.t_ns) * 1e-9;
    pacer_.WaitFor(t_s - static_cast<double>(run_.frames.front().t_ns) * 1e-9);
    try {
      frame->images.clear();
      for (std::size_t c = 0; c < run_.info.cameras.size(); ++c) {
        frame->images.push_back(io::LoadFrameImage(run_, k, c, image::ColorMode::kBgr));
      }
    } catch (const InputError& e) {
      *error = e.what();
      return ReadStatus::kError;
    }
    frame->t_s = t_s;
    frame->odometry = r.odom;
    frame->gt = r.gt;
    frame->gnss = r.gnss;
    return ReadStatus::kFrame;
  }

  io::RunInfo Info() const override {
    io::RunInfo info = run_.info;
    info.frame_count.reset();
    return info;
  }

 private:
  io::LoggedRun run_;
  Pacer pacer_;
  std::size_t next_ = 0;
};

class ImageFolderSource : public Source {
 public:
  ImageFolderSource(const fs::path& dir, double rate_hz, bool fast, double hfov_deg, const Clock* clock)
      : files_(datasets::ListImageFiles(dir)), rate_hz_(rate_hz), pacer_(clock, fast) {
    if (files_.empty()) throw InputError(dir, "no image files in the folder");
    size_ = datasets::ReadImageHeaderSize(files_.front());
    camera_ = NominalCamera("front", size_.width, size_.height, hfov_deg);
  }

  ReadStatus Read(Frame* frame, std::string* error) override {
    if (next_ >= files_.size()) return ReadStatus::kEnd;
    const std::size_t k = next_++;
    const double t_s = static_cast<double>(k) / rate_hz_;
    pacer_.WaitFor(t_s);
    try {
      frame->images = {image::ReadImageOfSize(files_[k], size_, image::ColorMode::kBgr)};
    } catch (const InputError& e) {
      *error = e.what();
      return ReadStatus::kError;
    }
    frame->t_s = t_s;
    return ReadStatus::kFrame;
  }

  io::RunInfo Info() const override {
    io::RunInfo info;
    info.source = "images";
    info.rate_hz = rate_hz_;
    info.cameras = {camera_};
    return info;
  }

 private:
  std::vector<fs::path> files_;
  double rate_hz_;
  Pacer pacer_;
  cv::Size size_;
  io::CameraInfo camera_;
  std::size_t next_ = 0;
};

class VideoSource : public Source {
 public:
  VideoSource(const VideoSourceOptions& o, const Clock* clock) : options_(o), clock_(clock) {
    if (o.devices.empty() || o.devices.size() > 2) throw InputError("video source: one or two devices");
    captures_.resize(o.devices.size());
    for (std::size_t i = 0; i < o.devices.size(); ++i) {
      if (!Open(i)) throw InputError(o.devices[i], o.is_file ? "cannot open the video file" : "cannot open the camera");
    }
    // The first frame tells the true size (a camera may choose another than asked).
    std::string error;
    if (Grab(&first_, &error) != ReadStatus::kFrame) throw InputError(o.devices[0], "no first frame: " + error);
    const std::vector<std::string> names = o.devices.size() == 2 ? std::vector<std::string>{"left", "right"}
                                                                 : std::vector<std::string>{"front"};
    for (std::size_t i = 0; i < names.size(); ++i) {
      cameras_.push_back(NominalCamera(names[i], first_[i].cols, first_[i].rows, o.hfov_deg));
    }
    start_ns_ = clock_->NowNs();
  }

  ReadStatus Read(Frame* frame, std::string* error) override {
    if (!first_.empty()) {
      frame->images = std::move(first_);
      first_.clear();
    } else {
      const ReadStatus status = Grab(&frame->images, error);
      if (status != ReadStatus::kFrame) return status;
    }
    for (std::size_t i = 0; i < frame->images.size(); ++i) {
      const cv::Mat& m = frame->images[i];
      if (m.cols != cameras_[i].width_px || m.rows != cameras_[i].height_px) {
        *error = fmt::format("{}: frame of {}x{} instead of {}x{}", options_.devices[i], m.cols, m.rows,
                             cameras_[i].width_px, cameras_[i].height_px);
        return ReadStatus::kError;
      }
    }
    frame->t_s = NsToSeconds(clock_->NowNs() - start_ns_);
    return ReadStatus::kFrame;
  }

  io::RunInfo Info() const override {
    io::RunInfo info;
    info.source = options_.is_file ? "video" : "camera";
    info.scenario = options_.devices[0];
    info.rate_hz = options_.rate_hz;
    info.cameras = cameras_;
    return info;
  }

 private:
  bool Open(std::size_t i) {
    cv::VideoCapture& cap = captures_[i];
    const std::string& dev = options_.devices[i];
    // A camera index ("0"), else a device path; an index past int's range is a path that
    // will not open (std::stoi threw out_of_range on it).
    const std::optional<int> index = options_.is_file ? std::nullopt : ParseInteger<int>(dev);
    if (index && *index >= 0) {
      cap.open(*index, cv::CAP_V4L2);
    } else {
      cap.open(dev, options_.is_file ? cv::CAP_ANY : cv::CAP_V4L2);
    }
    if (!cap.isOpened()) return false;
    if (!options_.is_file) {
      cap.set(cv::CAP_PROP_FRAME_WIDTH, options_.width_px);
      cap.set(cv::CAP_PROP_FRAME_HEIGHT, options_.height_px);
      cap.set(cv::CAP_PROP_FPS, options_.rate_hz);
      cap.set(cv::CAP_PROP_BUFFERSIZE, 1);  // the newest frame, not a queue of old ones
    }
    return true;
  }

  // Grabs every camera first, then decodes, so a stereo pair is as close in time as two
  // webcams allow.
  ReadStatus Grab(std::vector<cv::Mat>* images, std::string* error) {
    for (std::size_t i = 0; i < captures_.size(); ++i) {
      if (!captures_[i].isOpened() || !captures_[i].grab()) {
        if (options_.is_file) return ReadStatus::kEnd;
        *error = fmt::format("{}: no frame (camera disconnected?)", options_.devices[i]);
        Reopen(i);
        return ReadStatus::kError;
      }
    }
    images->assign(captures_.size(), cv::Mat());
    for (std::size_t i = 0; i < captures_.size(); ++i) {
      if (!captures_[i].retrieve((*images)[i]) || (*images)[i].empty()) {
        if (options_.is_file) return ReadStatus::kEnd;
        *error = fmt::format("{}: frame could not be decoded", options_.devices[i]);
        return ReadStatus::kError;
      }
      (*images)[i] = (*images)[i].clone();
    }
    return ReadStatus::kFrame;
  }

  void Reopen(std::size_t i) {
    const std::int64_t now = clock_->NowNs();
    if (now - last_reopen_ns_ < SecondsToNs(options_.reopen_interval_s)) return;
    last_reopen_ns_ = now;
    captures_[i].release();
    Open(i);
  }

  VideoSourceOptions options_;
  const Clock* clock_;
  std::vector<cv::VideoCapture> captures_;
  std::vector<io::CameraInfo> cameras_;
  std::vector<cv::Mat> first_;
  std::int64_t start_ns_ = 0;
  std::int64_t last_reopen_ns_ = 0;
};

}  // namespace

io::CameraInfo NominalCamera(const std::string& name, int width_px, int height_px, double hfov_deg) {
  io::CameraInfo c;
  c.name = name;
  c.width_px = width_px;
  c.height_px = height_px;
  c.fx_px = c.fy_px = 0.5 * width_px / std::tan(0.5 * hfov_deg * std::numbers::pi / 180.0);
  c.cx_px = 0.5 * (width_px - 1);
  c.cy_px = 0.5 * (height_px - 1);
  return c;
}

std::unique_ptr<Source> MakeLoggedRunSource(const fs::path& dir, bool fast, const Clock* clock) {
  return std::make_unique<LoggedRunSource>(dir, fast, clock);
}

std::unique_ptr<Source> MakeImageFolderSource(const fs::path& dir, double rate_hz, bool fast, double hfov_deg,
                                              const Clock* clock) {
  return std::make_unique<ImageFolderSource>(dir, rate_hz, fast, hfov_deg, clock);
}

std::unique_ptr<Source> MakeVideoSource(const VideoSourceOptions& options, const Clock* clock) {
  return std::make_unique<VideoSource>(options, clock);
}

}  // namespace otsv::runner
