#include "otsv/image/synthetic.h"

#include <opencv2/imgproc.hpp>

#include <random>

namespace otsv::image {

cv::Mat MakeSyntheticTexture(cv::Size size, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> grey(20, 235);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  cv::Mat img(size, CV_8UC1, cv::Scalar(128));
  const int shapes = size.area() / 400;
  for (int k = 0; k < shapes; ++k) {
    const cv::Point c(static_cast<int>(u(rng) * size.width), static_cast<int>(u(rng) * size.height));
    const int rx = 3 + static_cast<int>(u(rng) * size.width / 12.0);
    const int ry = 3 + static_cast<int>(u(rng) * size.height / 12.0);
    const cv::Scalar colour(grey(rng));
    if (u(rng) < 0.5) {
      cv::rectangle(img, cv::Rect(c.x - rx, c.y - ry, 2 * rx, 2 * ry), colour, cv::FILLED);
    } else {
      cv::ellipse(img, c, cv::Size(rx, ry), u(rng) * 180.0, 0, 360, colour, cv::FILLED,
                  cv::LINE_AA);
    }
  }
  // Fine texture so that flat shapes still have some gradient, then a light blur that keeps
  // the image band-limited enough for sub-pixel interpolation.
  cv::Mat noise(size, CV_16SC1);
  cv::RNG cv_rng(seed);
  cv_rng.fill(noise, cv::RNG::NORMAL, 0, 6);
  cv::Mat sum;
  img.convertTo(sum, CV_16SC1);
  sum += noise;
  sum.convertTo(img, CV_8UC1);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 0.8);
  return img;
}

}  // namespace otsv::image
