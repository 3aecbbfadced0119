#include "registration/prior.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

using namespace registration;

namespace {

Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n;
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

Eigen::Matrix3Xd random_points(std::mt19937& rng, int count) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix3Xd p(3, count);
  for (int c = 0; c < count; ++c) p.col(c) = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return p;
}

}  // namespace

TEST(FitRotation, RecoversARigidMotion) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix3d r = random_rotation(rng);
    const Eigen::Matrix3Xd x = random_points(rng, 3 + trial % 5);
    const Eigen::Matrix3Xd z = (r * x).colwise() + Eigen::Vector3d(0.3, -2.0, 5.0);
    const auto fit = fit_rotation(x, z);
    ASSERT_TRUE(fit);
    EXPECT_LT((*fit - r).norm(), 1e-9);  // exact data: only rounding
  }
}

TEST(FitRotation, RefusesUndeterminedRotations) {
  Eigen::Matrix3Xd two(3, 2), line(3, 4);
  two << 0, 1, 0, 0, 0, 0;
  line << 0, 1, 2, 3, 0, 0, 0, 0, 0, 0, 0, 0;
  EXPECT_FALSE(fit_rotation(two, two));
  EXPECT_FALSE(fit_rotation(line, line));
}

TEST(RotationRule, IsExactForARotatedScaledPart) {
  // A part that moved rigidly (rotation q, translation, uniform scale k) between the mesh and the
  // markers: with M_p = q the rule returns exactly where marker n sits on the mesh.
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix3d q = random_rotation(rng);
    const double k = 0.5 + trial * 0.1;
    const Eigen::Matrix3Xd mesh = random_points(rng, 3);  // pivot, s, n
    const Eigen::Matrix3Xd marker = ((k * q) * mesh).colwise() + Eigen::Vector3d(1, 2, 3);
    const Eigen::Vector3d got =
        rotation_rule(mesh.col(0), mesh.col(1), marker.col(0), marker.col(1), marker.col(2), q);
    EXPECT_LT((got - mesh.col(2)).norm(), 1e-9);
  }
}

TEST(RotationRule, MatchesTheFormulaStepByStep) {
  // x_n = R M_p^-1 M_a M_p x_s with an M_p that is not the true motion: compare with the
  // paper's axis-angle form written out (alpha = acos of the cosine, axis = normalised cross).
  std::mt19937 rng(8);
  const Eigen::Matrix3d m_p = random_rotation(rng);
  const Eigen::Matrix3Xd p = random_points(rng, 5);
  const Eigen::Vector3d mesh_p = p.col(0), mesh_s = p.col(1), z_p = p.col(2), z_s = p.col(3),
                        z_n = p.col(4);
  const Eigen::Vector3d a = z_s - z_p, b = z_n - z_p;
  const double alpha = std::acos(a.dot(b) / (a.norm() * b.norm()));
  const Eigen::Vector3d axis = a.cross(b) / (a.norm() * b.norm() * std::sin(alpha));
  const Eigen::Matrix3d m_a = Eigen::AngleAxisd(alpha, axis).toRotationMatrix();
  const Eigen::Vector3d expected =
      mesh_p + (b.norm() / a.norm()) * (m_p.inverse() * m_a * m_p * (mesh_s - mesh_p));
  EXPECT_LT((rotation_rule(mesh_p, mesh_s, z_p, z_s, z_n, m_p) - expected).norm(), 1e-12);
}
