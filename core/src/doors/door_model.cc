#include "otsv/doors/door_model.h"

#include <algorithm>
#include <stdexcept>

namespace otsv::doors {

namespace {
constexpr std::array<std::string_view, kNumCues> kNames = {
    "width",   "ratio",      "edge_gradient",   "top_edge",  "bottom_edge", "color",
    "texture", "kick_plate", "vanishing_point", "concavity", "bottom_gap"};
constexpr std::array<std::string_view, kNumCues> kSymbols = {"f1", "f2", "g1", "g2", "g3", "g4",
                                                             "g5", "g6", "g7", "g8", "g9"};
}  // namespace

std::string_view CueName(std::size_t index) {
  if (index >= kNumCues) throw std::out_of_range("CueName: index out of range");
  return kNames[index];
}

std::string_view CueSymbol(std::size_t index) {
  if (index >= kNumCues) throw std::out_of_range("CueSymbol: index out of range");
  return kSymbols[index];
}

double DoorHypothesis::BoxX0() const { return std::min(x_l, x_r) + 0.5; }
double DoorHypothesis::BoxX1() const { return std::max(x_l, x_r) + 0.5; }
double DoorHypothesis::BoxY0() const { return std::min(y_lt, y_rt) + 0.5; }
double DoorHypothesis::BoxY1() const { return std::max(y_lb, y_rb) + 0.5; }

double BoxIou(double ax0, double ay0, double ax1, double ay1, double bx0, double by0, double bx1, double by1) {
  const double iw = std::min(ax1, bx1) - std::max(ax0, bx0);
  const double ih = std::min(ay1, by1) - std::max(ay0, by0);
  const double area_a = std::max(0.0, ax1 - ax0) * std::max(0.0, ay1 - ay0);
  const double area_b = std::max(0.0, bx1 - bx0) * std::max(0.0, by1 - by0);
  if (iw <= 0 || ih <= 0 || area_a <= 0 || area_b <= 0) return 0.0;
  const double inter = iw * ih;
  return inter / (area_a + area_b - inter);
}

double HypothesisIou(const DoorHypothesis& a, const DoorHypothesis& b, int width, int height) {
  auto cx = [&](double v) { return std::clamp(v, 0.0, static_cast<double>(width)); };
  auto cy = [&](double v) { return std::clamp(v, 0.0, static_cast<double>(height)); };
  return BoxIou(cx(a.BoxX0()), cy(a.BoxY0()), cx(a.BoxX1()), cy(a.BoxY1()), cx(b.BoxX0()), cy(b.BoxY0()),
                cx(b.BoxX1()), cy(b.BoxY1()));
}

}  // namespace otsv::doors
