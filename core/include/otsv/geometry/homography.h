#pragma once

// Plane-to-plane homographies: the normalised DLT from four or more point
// correspondences (Hartley and Zisserman, Alg. 4.2; the floor calibration of Sec. 5.2 of
// the dissertation, a sheet of known size on the floor), its refinement by non-linear
// least squares on the reprojection error (Ceres), the normalised extended DLT from points
// and lines (Algorithm Homography of Sec. 5.7), and the 1D perspective map of Algorithm
// DoorWidth (Sec. 5.6, Method 2).
//
// Convention: dst ~ H * src for homogeneous 2D points (x, y, 1).

#include <Eigen/Core>

#include <vector>

namespace otsv::geometry {

// Normalised DLT from n >= 4 correspondences src[i] -> dst[i]. Each set is translated to
// its centroid and scaled to a mean distance of sqrt(2) before the SVD. H is returned
// scaled to H(2, 2) = 1 when that entry is not (nearly) zero, else to unit norm. Throws
// std::invalid_argument for fewer than 4 points, different counts, non-finite values or a
// degenerate configuration (three of four points collinear, coincident points).
Eigen::Matrix3d HomographyDlt(const std::vector<Eigen::Vector2d>& src,
                              const std::vector<Eigen::Vector2d>& dst);

// Refines H by minimising sum_i ||dst_i - pi(H src_i)||^2 over the 8 free entries of H
// (H(2, 2) held at 1) with Ceres' Levenberg-Marquardt. Returns the refined H; the input
// when the solver fails. `final_rms_px` (optional) gets the RMS reprojection error.
Eigen::Matrix3d RefineHomography(const Eigen::Matrix3d& H, const std::vector<Eigen::Vector2d>& src,
                                 const std::vector<Eigen::Vector2d>& dst, double* final_rms_px = nullptr);

// A line a x + b y + c = 0 as the homogeneous vector (a, b, c).
using Line2 = Eigen::Vector3d;

// Normalised extended DLT from point and line correspondences (Sec. 5.7, Algorithm
// Homography): points x_i -> x'_i with x' ~ H x, lines l_i -> l'_i with l' ~ H^-T l, so
// l ~ H^T l'. n + m >= 4 (and enough of them in general position). The normalising
// similarity T of each side comes from its points (step 1; identity scale from the lines'
// own when there are fewer than two points) and lines are carried by T^-T (step 2).
// Throws std::invalid_argument when there are too few correspondences or they are
// degenerate.
Eigen::Matrix3d HomographyFromPointsAndLines(const std::vector<Eigen::Vector2d>& src_points,
                                             const std::vector<Eigen::Vector2d>& dst_points,
                                             const std::vector<Line2>& src_lines,
                                             const std::vector<Line2>& dst_lines);

// Maps a 2D point through H (homogeneous division).
Eigen::Vector2d Apply(const Eigen::Matrix3d& H, const Eigen::Vector2d& p);

// Algorithm DoorWidth (Sec. 5.6, Method 2): image coordinates along a line in the image
// (the wall-floor line), measured from point a (coordinate 0), with the line's vanishing
// point at coordinate v; returns the world coordinate of an image coordinate b in the
// frame where A = 0 and the vanishing point is at infinity: B = H_2x2 (b, 1) with
// H_2x2 = [1/v 0; -1/v 1], so B = b / (v - b) (in an unknown common unit). Relative
// widths of doors on the same wall compare B - A with D - C.
double WorldCoordinateAlongLine(double b, double v);

}  // namespace otsv::geometry
