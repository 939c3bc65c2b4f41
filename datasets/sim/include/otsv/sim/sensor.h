#pragma once

// What a cheap webcam does to the rendered image, applied frame by frame: a global lighting
// factor that changes over time (clouds, sun to shade), auto-gain (the exposure follows the
// mean brightness with a lag, so a lighting change first shows and is then corrected), sensor
// noise, and optional JPEG compression. Deterministic for a seed.

#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace otsv::sim {

struct SensorOptions {
  // Global lighting: the scene's brightness is multiplied by this factor, interpolated
  // linearly between (time_s, factor) keys; empty: always 1.
  std::vector<std::pair<double, double>> lighting_keys;
  // Auto-gain: the gain moves towards target_mean / (mean brightness before gain) with this
  // time constant; 0 disables it (gain stays 1).
  double auto_gain_time_constant_s = 0.0;
  double auto_gain_target_mean = 110.0;
  double max_gain = 4.0;
  // Additive Gaussian noise, grey levels.
  double noise_sigma = 0.0;
  // JPEG quality 1..100; 0: no compression.
  int jpeg_quality = 0;

  bool Check(std::string* error) const;
};

class SensorModel {
 public:
  SensorModel(const SensorOptions& options, std::uint32_t seed);

  // The camera's image at time t_s (seconds, increasing from call to call) of a rendered
  // 8-bit BGR or grey image.
  cv::Mat Apply(const cv::Mat& rendered, double t_s);

  double gain() const { return gain_; }
  // The lighting factor at t_s.
  double LightingAt(double t_s) const;

 private:
  SensorOptions options_;
  std::mt19937 rng_;
  double gain_ = 1.0;
  double last_t_s_ = 0.0;
  bool first_ = true;
};

}  // namespace otsv::sim
