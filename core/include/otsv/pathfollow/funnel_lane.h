#pragma once

// The funnel lane's qualitative control law (Sec. 3.1).
//
// Image coordinates u are horizontal pixel coordinates relative to the principal point,
// positive to the right (Sec. 3.1, Fig. 3.1). For a feature seen at u_c in the current image
// and at u_d in the milestone (destination) image, the funnel constraints are
//     |u_c| < |u_d|                 (Constraint 1)
//     sign(u_c) = sign(u_d)         (Constraint 2),
// and the feature's desired heading (Sec. 3.1.2) is
//     theta_d = gamma min{u_c, phi(u_c, u_d)}   if u_c > 0 and u_c > u_d
//               gamma max{u_c, phi(u_c, u_d)}   if u_c < 0 and u_c < u_d
//               0                               otherwise,
// with phi(u_c, u_d) = sgn(u_c - u_d) sqrt((u_c - u_d)^2 / 2), the signed distance to the
// line u_c = u_d. A positive theta_d means "turn right" (the dissertation's sign); the
// robot's turn rate is counter-clockwise positive, so a controller turns by -theta_d.
//
// Eq. (3.1) combines the mean over all N features (those that plead ignorance count as
// zeros) with the heading theta_o that the taught odometry asks for:
//     theta_d = beta (1/N) sum_i theta_d^(i) + (1 - beta) theta_o.

#include <span>

namespace otsv::pathfollow {

struct FeaturePair {
  double u_current_px = 0.0;
  double u_milestone_px = 0.0;
};

enum class Vote { kLeft = -1, kNone = 0, kRight = 1 };

// phi(u_c, u_d) of Sec. 3.1.2.
double SignedDistanceToDiagonal(double u_current_px, double u_milestone_px);

// theta_d^(i) of Sec. 3.1.2 in radians (positive: turn right); gamma converts pixels to
// radians.
double FeatureHeadingRight(double u_current_px, double u_milestone_px, double gamma_rad_per_px);

// Which way one feature votes (the sign of FeatureHeadingRight).
Vote FeatureVote(double u_current_px, double u_milestone_px);

// Eq. (3.1): beta times the mean feature heading plus (1 - beta) times the odometry heading
// theta_o (both positive to the right). With no features the visual term is zero, so the
// result is (1 - beta) theta_o. beta must lie in [0, 1].
double CombinedHeadingRight(std::span<const FeaturePair> features, double gamma_rad_per_px,
                            double beta, double odometry_heading_right_rad);

// Eq. (3.3), the normalised coordinate of Fig. 3.10: [0, 1] "do not turn", above 1 "turn
// right", below 0 "turn left". u_milestone must not be zero.
double NormalizedCoordinate(double u_current_px, double u_milestone_px);

}  // namespace otsv::pathfollow
