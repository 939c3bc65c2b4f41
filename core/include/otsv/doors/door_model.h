#pragma once

// The door model of Sec. 5.1 of the dissertation: a door in an image is two vertical line
// segments l_l and l_r, d = (x_l, x_r, y_lt, y_lb, y_rt, y_rb): the columns of the two
// edges and the rows of their top and bottom ends (pixel centres at integers, y down).
// Its score is E(d) = Psi_data + Psi_prior of Eq. (5.3), a weighted sum of normalised
// cues (Eq. 5.4, 5.8): the two prior tests f1, f2 (Sec. 5.2) and the nine data tests
// g1..g9 (Sec. 5.3).

#include <array>
#include <cstddef>
#include <string_view>

namespace otsv::doors {

// The cues, in the order of the dissertation.
enum class Cue : int {
  kWidth = 0,           // f1, Eq. (5.5): width on the floor against w_hat
  kRatio,               // f2, Eq. (5.6)-(5.7): width over hinge height
  kEdgeGradient,        // g1, Eq. (5.9)
  kTopEdge,             // g2, Eq. (5.10)
  kBottomEdge,          // g3, Eq. (5.11)
  kColor,               // g4, Eq. (5.12)
  kTexture,             // g5, Eq. (5.13)
  kKickPlate,           // g6, Eq. (5.14)
  kVanishingPoint,      // g7, Eq. (5.15)-(5.16)
  kConcavity,           // g8, Eq. (5.17)-(5.19)
  kBottomGap,           // g9 ("g_g"), Eq. (5.20)
};
inline constexpr std::size_t kNumCues = 11;
using CueVector = std::array<double, kNumCues>;

// "width", "ratio", "edge_gradient", "top_edge", "bottom_edge", "color", "texture",
// "kick_plate", "vanishing_point", "concavity", "bottom_gap".
std::string_view CueName(std::size_t index);
// The dissertation's symbol: "f1", "f2", "g1", ..., "g9".
std::string_view CueSymbol(std::size_t index);

struct DoorHypothesis {
  double x_l = 0, x_r = 0;    // columns of the left and right edges
  double y_lt = 0, y_lb = 0;  // rows of the left edge's top and bottom
  double y_rt = 0, y_rb = 0;  // rows of the right edge's top and bottom
  double score = 0;           // E(d), Eq. (5.3), in [0, 1] with normalised weights
  CueVector cues{};           // f1, f2, g1..g9, each in [0, 1]

  // Bounding box in the pixel-corner convention (the top-left pixel covers [0, 1)^2), as
  // the data sets' boxes: x0 = min column + 0.5.
  double BoxX0() const;
  double BoxY0() const;
  double BoxX1() const;
  double BoxY1() const;
  double Width() const { return x_r - x_l; }
};

// Intersection over union of two boxes (x0, y0, x1, y1); 0 when either is empty.
double BoxIou(double ax0, double ay0, double ax1, double ay1, double bx0, double by0, double bx1, double by1);
// IoU of two hypotheses' boxes, each clipped to the image [0, width) x [0, height).
double HypothesisIou(const DoorHypothesis& a, const DoorHypothesis& b, int width, int height);

}  // namespace otsv::doors
