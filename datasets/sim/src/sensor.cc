#include "otsv/sim/sensor.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>

namespace otsv::sim {

bool SensorOptions::Check(std::string* error) const {
  auto fail = [&](const char* what) {
    if (error != nullptr) *error = what;
    return false;
  };
  for (std::size_t k = 0; k < lighting_keys.size(); ++k) {
    if (!(lighting_keys[k].second >= 0)) return fail("lighting factors must be >= 0");
    if (k > 0 && !(lighting_keys[k].first > lighting_keys[k - 1].first)) {
      return fail("lighting key times must increase");
    }
  }
  if (!(auto_gain_time_constant_s >= 0)) return fail("auto-gain time constant must be >= 0");
  if (!(auto_gain_target_mean > 0 && auto_gain_target_mean < 255)) {
    return fail("auto-gain target must be in (0, 255)");
  }
  if (!(max_gain >= 1)) return fail("max gain must be >= 1");
  if (!(noise_sigma >= 0)) return fail("noise sigma must be >= 0");
  if (jpeg_quality < 0 || jpeg_quality > 100) return fail("JPEG quality must be 0..100");
  return true;
}

SensorModel::SensorModel(const SensorOptions& options, std::uint32_t seed)
    : options_(options), rng_(seed) {}

double SensorModel::LightingAt(double t_s) const {
  const auto& keys = options_.lighting_keys;
  if (keys.empty()) return 1.0;
  if (t_s <= keys.front().first) return keys.front().second;
  if (t_s >= keys.back().first) return keys.back().second;
  const auto next = std::find_if(keys.begin(), keys.end(), [&](const auto& k) { return k.first > t_s; });
  const auto prev = next - 1;
  const double a = (t_s - prev->first) / (next->first - prev->first);
  return prev->second + a * (next->second - prev->second);
}

cv::Mat SensorModel::Apply(const cv::Mat& rendered, double t_s) {
  CV_Assert(rendered.depth() == CV_8U);
  cv::Mat f;
  rendered.convertTo(f, CV_32F, LightingAt(t_s));
  if (options_.auto_gain_time_constant_s > 0) {
    // Exposure control sees the scene before the gain and lags behind it (first order).
    const cv::Scalar m = cv::mean(f);
    const double mean = (m[0] + m[1] + m[2]) / std::max(1, rendered.channels());
    const double wanted = std::clamp(options_.auto_gain_target_mean / std::max(mean, 1.0),
                                     1.0 / options_.max_gain, options_.max_gain);
    if (first_) {
      gain_ = wanted;
    } else {
      const double dt = std::max(t_s - last_t_s_, 0.0);
      gain_ += (wanted - gain_) * (1.0 - std::exp(-dt / options_.auto_gain_time_constant_s));
    }
    f *= gain_;
  }
  first_ = false;
  last_t_s_ = t_s;
  if (options_.noise_sigma > 0) {
    cv::Mat noise(f.size(), f.type());
    std::normal_distribution<float> n(0.0f, static_cast<float>(options_.noise_sigma));
    for (int y = 0; y < noise.rows; ++y) {
      float* row = noise.ptr<float>(y);
      for (int x = 0; x < noise.cols * noise.channels(); ++x) row[x] = n(rng_);
    }
    f += noise;
  }
  cv::Mat out;
  f.convertTo(out, CV_8U);  // rounds and saturates, as a sensor clips
  if (options_.jpeg_quality > 0) {
    std::vector<unsigned char> bytes;
    cv::imencode(".jpg", out, bytes, {cv::IMWRITE_JPEG_QUALITY, options_.jpeg_quality});
    out = cv::imdecode(bytes, rendered.channels() == 1 ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
  }
  return out;
}

}  // namespace otsv::sim
