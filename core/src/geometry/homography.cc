#include "otsv/geometry/homography.h"

#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <cmath>
#include <stdexcept>

namespace otsv::geometry {
namespace {

// Hartley's normalisation (step 1 of Algorithm Homography, Sec. 5.7): centroid to the
// origin, mean distance sqrt(2).
Eigen::Matrix3d NormalisingTransform(const std::vector<Eigen::Vector2d>& points) {
  Eigen::Matrix3d T = Eigen::Matrix3d::Identity();
  if (points.size() < 2) return T;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const auto& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  double mean_distance = 0;
  for (const auto& p : points) mean_distance += (p - centroid).norm();
  mean_distance /= static_cast<double>(points.size());
  if (!(mean_distance > 1e-12)) throw std::invalid_argument("homography: all points coincide");
  const double s = std::sqrt(2.0) / mean_distance;
  T << s, 0, -s * centroid.x(), 0, s, -s * centroid.y(), 0, 0, 1;
  return T;
}

void CheckFinite(const std::vector<Eigen::Vector2d>& points) {
  for (const auto& p : points) {
    if (!p.allFinite()) throw std::invalid_argument("homography: a point is not finite");
  }
}

bool ThreeCollinear(const std::vector<Eigen::Vector2d>& p) {
  // Only meaningful for the minimal case of four points, where it makes H undetermined.
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d& a = p[(i + 1) % 4];
    const Eigen::Vector2d& b = p[(i + 2) % 4];
    const Eigen::Vector2d& c = p[(i + 3) % 4];
    const double area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    if (std::abs(area) < 1e-9 * std::max(1.0, (b - a).squaredNorm() + (c - a).squaredNorm())) return true;
  }
  return false;
}

Eigen::Matrix3d Normalised(const Eigen::Matrix3d& H) {
  if (std::abs(H(2, 2)) > 1e-12 * H.norm()) return H / H(2, 2);
  return H / H.norm();
}

// The null vector of A (rows of the DLT), as H; throws when it is not unique.
Eigen::Matrix3d SolveNullVector(const Eigen::MatrixXd& A_in) {
  // At least 9 rows, so that the SVD gives all 9 singular values (the minimal case has 8).
  Eigen::MatrixXd A = A_in;
  if (A.rows() < 9) {
    A.conservativeResize(9, 9);
    A.bottomRows(9 - A_in.rows()).setZero();
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const Eigen::VectorXd& s = svd.singularValues();
  if (s.size() < 9 || s(7) < 1e-10 * s(0)) {
    throw std::invalid_argument("homography: degenerate correspondences (solution not unique)");
  }
  const Eigen::VectorXd h = svd.matrixV().col(8);
  Eigen::Matrix3d H;
  H << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  return H;
}

// Two rows per point (step 4 of Algorithm Homography): x' x (H x) = 0.
void AddPointRows(const Eigen::Vector2d& x, const Eigen::Vector2d& xp, int row, Eigen::MatrixXd* A) {
  A->row(row) << -x.x(), -x.y(), -1, 0, 0, 0, xp.x() * x.x(), xp.x() * x.y(), xp.x();
  A->row(row + 1) << 0, 0, 0, -x.x(), -x.y(), -1, xp.y() * x.x(), xp.y() * x.y(), xp.y();
}

// Two rows per line (step 5): l x (H^T l') = 0 for l = (a, b, c), l' = (a', b', c'),
// entries of h in row-major order. With c = c' = 1 these are the rows of the text up to
// sign.
void AddLineRows(const Line2& l, const Line2& lp, int row, Eigen::MatrixXd* A) {
  // l ~ H^T l', i.e. l x (H^T l') = 0, of which two rows are independent. Algorithm
  // Homography writes lines as (a, b, 1) and takes the two rows that divide by c; for a line
  // through (or near) the origin of the normalised frame c is (nearly) zero and those rows
  // say one thing twice, so the two rows that hold l's largest component are taken instead
  // (the same rows as the algorithm's when |c| is the largest).
  using Row = Eigen::Matrix<double, 1, 9>;
  auto u = [&](int i) {  // (H^T l')_i as a row over h = (h11, h12, ..., h33)
    Row r = Row::Zero();
    for (int j = 0; j < 3; ++j) r(3 * j + i) = lp(j);
    return r;
  };
  const double a = l(0), b = l(1), c = l(2);
  const Row r0 = b * u(2) - c * u(1), r1 = c * u(0) - a * u(2), r2 = a * u(1) - b * u(0);
  int largest = 0;
  l.cwiseAbs().maxCoeff(&largest);
  switch (largest) {
    case 0: A->row(row) = r1, A->row(row + 1) = r2; break;  // |a| largest
    case 1: A->row(row) = r0, A->row(row + 1) = r2; break;  // |b|
    default: A->row(row) = r0, A->row(row + 1) = r1; break;  // |c|
  }
}

struct ReprojectionCost {
  ReprojectionCost(const Eigen::Vector2d& src, const Eigen::Vector2d& dst) : src_(src), dst_(dst) {}
  template <typename T>
  bool operator()(const T* const h, T* residual) const {
    const T x = T(src_.x()), y = T(src_.y());
    const T w = h[6] * x + h[7] * y + T(1.0);
    residual[0] = (h[0] * x + h[1] * y + h[2]) / w - T(dst_.x());
    residual[1] = (h[3] * x + h[4] * y + h[5]) / w - T(dst_.y());
    return true;
  }
  Eigen::Vector2d src_, dst_;
};

}  // namespace

Eigen::Vector2d Apply(const Eigen::Matrix3d& H, const Eigen::Vector2d& p) {
  const Eigen::Vector3d q = H * p.homogeneous();
  return q.hnormalized();
}

Eigen::Matrix3d HomographyDlt(const std::vector<Eigen::Vector2d>& src,
                              const std::vector<Eigen::Vector2d>& dst) {
  if (src.size() != dst.size()) throw std::invalid_argument("homography: point counts differ");
  if (src.size() < 4) throw std::invalid_argument("homography: needs at least 4 correspondences");
  CheckFinite(src);
  CheckFinite(dst);
  if (src.size() == 4 && (ThreeCollinear(src) || ThreeCollinear(dst))) {
    throw std::invalid_argument("homography: three of the four points are collinear");
  }
  const Eigen::Matrix3d T = NormalisingTransform(src);
  const Eigen::Matrix3d Tp = NormalisingTransform(dst);
  Eigen::MatrixXd A(2 * static_cast<int>(src.size()), 9);
  for (std::size_t i = 0; i < src.size(); ++i) {
    AddPointRows(Apply(T, src[i]), Apply(Tp, dst[i]), 2 * static_cast<int>(i), &A);
  }
  // Denormalise: H = T'^-1 H~ T.
  return Normalised(Tp.inverse() * SolveNullVector(A) * T);
}

Eigen::Matrix3d RefineHomography(const Eigen::Matrix3d& H_in, const std::vector<Eigen::Vector2d>& src,
                                 const std::vector<Eigen::Vector2d>& dst, double* final_rms_px) {
  if (src.size() != dst.size() || src.empty()) throw std::invalid_argument("homography: point counts differ");
  if (!(std::abs(H_in(2, 2)) > 1e-12)) return H_in;  // the parametrisation needs H(2, 2) != 0
  const Eigen::Matrix3d H0 = H_in / H_in(2, 2);
  double h[8] = {H0(0, 0), H0(0, 1), H0(0, 2), H0(1, 0), H0(1, 1), H0(1, 2), H0(2, 0), H0(2, 1)};
  ceres::Problem problem;
  for (std::size_t i = 0; i < src.size(); ++i) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<ReprojectionCost, 2, 8>(new ReprojectionCost(src[i], dst[i])), nullptr, h);
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 50;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  Eigen::Matrix3d H = H0;
  if (summary.IsSolutionUsable()) H << h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], 1.0;
  if (final_rms_px != nullptr) {
    double sum = 0;
    for (std::size_t i = 0; i < src.size(); ++i) sum += (Apply(H, src[i]) - dst[i]).squaredNorm();
    *final_rms_px = std::sqrt(sum / static_cast<double>(src.size()));
  }
  return H;
}

Eigen::Matrix3d HomographyFromPointsAndLines(const std::vector<Eigen::Vector2d>& src_points,
                                             const std::vector<Eigen::Vector2d>& dst_points,
                                             const std::vector<Line2>& src_lines,
                                             const std::vector<Line2>& dst_lines) {
  if (src_points.size() != dst_points.size() || src_lines.size() != dst_lines.size()) {
    throw std::invalid_argument("homography: correspondence counts differ");
  }
  const std::size_t n = src_points.size(), m = src_lines.size();
  if (n + m < 4) throw std::invalid_argument("homography: needs at least 4 points and lines in all");
  CheckFinite(src_points);
  CheckFinite(dst_points);
  const Eigen::Matrix3d T = NormalisingTransform(src_points);
  const Eigen::Matrix3d Tp = NormalisingTransform(dst_points);
  // Lines move by the inverse transpose of the point transform (step 2).
  const Eigen::Matrix3d T_lines = T.inverse().transpose();
  const Eigen::Matrix3d Tp_lines = Tp.inverse().transpose();
  Eigen::MatrixXd A(2 * static_cast<int>(n + m), 9);
  for (std::size_t i = 0; i < n; ++i) {
    AddPointRows(Apply(T, src_points[i]), Apply(Tp, dst_points[i]), 2 * static_cast<int>(i), &A);
  }
  for (std::size_t j = 0; j < m; ++j) {
    if (!src_lines[j].allFinite() || !dst_lines[j].allFinite() || src_lines[j].head<2>().norm() == 0 ||
        dst_lines[j].head<2>().norm() == 0) {
      throw std::invalid_argument("homography: a line is degenerate or not finite");
    }
    const Line2 l = (T_lines * src_lines[j]).normalized();
    const Line2 lp = (Tp_lines * dst_lines[j]).normalized();
    AddLineRows(l, lp, 2 * static_cast<int>(n + j), &A);
  }
  return Normalised(Tp.inverse() * SolveNullVector(A) * T);
}

double WorldCoordinateAlongLine(double b, double v) {
  // B = H_2x2 (b, 1) = (b / v, 1 - b / v) -> b / (v - b).
  return b / (v - b);
}

}  // namespace otsv::geometry
