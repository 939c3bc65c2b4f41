#include "otsv/person/affine_motion.h"

#include <gtest/gtest.h>

#include <random>

namespace otsv::person {
namespace {

// Features f_{t+1} at random (x, y, d) and f_t = H f_{t+1} (Eq. 4.1) for a known H.
std::vector<FeatureMotion> Synthetic(const Affine3& h, int n, std::mt19937* rng) {
  std::uniform_real_distribution<double> ux(0, 320), uy(0, 240), ud(2, 20);
  std::vector<FeatureMotion> out;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d cur(ux(*rng), uy(*rng), ud(*rng));
    out.push_back({h.leftCols<3>() * cur + h.col(3), cur});
  }
  return out;
}

Affine3 KnownH() {
  Affine3 h;
  // A small rotation and scale in the image, disparity growing as the robot approaches.
  h << 0.99, -0.02, 0.05, 3.0,  //
      0.015, 1.01, 0.0, -2.0,   //
      0.0, 0.0, 0.97, 0.1;
  return h;
}

TEST(AffineMotionTest, Eq42RecoversHFromExactFeatures) {
  std::mt19937 rng(1);
  const std::vector<FeatureMotion> m = Synthetic(KnownH(), 20, &rng);
  std::vector<int> all(m.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  const Affine3 h = FitAffine3(m, all);
  EXPECT_LT((h - KnownH()).cwiseAbs().maxCoeff(), 1e-6);
  for (const FeatureMotion& f : m) EXPECT_LT(AffineResidual(h, f), 1e-6);
}

TEST(AffineMotionTest, RansacFindsTheBackgroundAmongOutliers) {
  std::mt19937 rng(2);
  std::vector<FeatureMotion> m = Synthetic(KnownH(), 60, &rng);
  std::normal_distribution<double> noise(0, 0.3);
  for (FeatureMotion& f : m) f.prev += Eigen::Vector3d(noise(rng), noise(rng), 0.3 * noise(rng));
  // 45 outliers (more than the 60 inliers' 43%): a person moving 8 px right, and random ones.
  Affine3 person = Affine3::Zero();
  person.leftCols<3>().setIdentity();
  person(0, 3) = -8.0;
  for (const FeatureMotion& f : Synthetic(person, 25, &rng)) m.push_back(f);
  std::uniform_real_distribution<double> jump(-15, 15);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d cur(jump(rng) + 160, jump(rng) + 120, 10);
    m.push_back({cur + Eigen::Vector3d(jump(rng), jump(rng), 0), cur});
  }
  std::vector<int> all(m.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  const RansacResult r = RansacAffine3(m, all, RansacOptions{});
  ASSERT_TRUE(r.found);
  int true_in = 0, false_in = 0;
  for (int i : r.inliers) (i < 60 ? true_in : false_in)++;
  EXPECT_GE(true_in, 55);
  EXPECT_LE(false_in, 2);
  // The motion of a new background point is predicted within a pixel.
  const Eigen::Vector3d p(100, 50, 8);
  const Eigen::Vector3d predicted = r.h.leftCols<3>() * p + r.h.col(3);
  const Eigen::Vector3d truth = KnownH().leftCols<3>() * p + KnownH().col(3);
  EXPECT_LT((predicted - truth).norm(), 1.0);
}

TEST(AffineMotionTest, TooFewCandidatesFindNothing) {
  std::mt19937 rng(3);
  const std::vector<FeatureMotion> m = Synthetic(KnownH(), 4, &rng);
  const std::vector<int> all = {0, 1, 2, 3};
  EXPECT_FALSE(RansacAffine3(m, all, RansacOptions{}).found);
}

}  // namespace
}  // namespace otsv::person
