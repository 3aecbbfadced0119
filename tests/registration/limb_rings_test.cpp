// Rings along a limb (priors/limb_rings.hpp) on tubes whose cross-sections are known in closed
// form: a straight tube, and one bent at a right angle, as an arm bends at the elbow.

#include "priors/limb_rings.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

using registration::detail::LimbRings;
using Vec = Eigen::Vector3d;

namespace {

// A tube of radius r around a polyline path, `around` vertices per ring, a ring every `step`
// metres of path, triangulated between consecutive rings.
struct Tube {
  Eigen::MatrixX3d V;
  std::vector<Eigen::Vector3i> faces;
  int around = 0, rings = 0;
};
Tube tube(const std::vector<Vec>& centres, const std::vector<Vec>& normals, double r, int around) {
  Tube t;
  t.around = around;
  t.rings = int(centres.size());
  t.V.resize(t.rings * around, 3);
  for (int i = 0; i < t.rings; ++i) {
    const Vec n = normals[std::size_t(i)], a = n.unitOrthogonal(), b = n.cross(a);
    for (int j = 0; j < around; ++j) {
      const double phi = 2.0 * M_PI * j / around;
      t.V.row(i * around + j) =
          centres[std::size_t(i)] + r * (std::cos(phi) * a + std::sin(phi) * b);
    }
  }
  for (int i = 0; i + 1 < t.rings; ++i)
    for (int j = 0; j < around; ++j) {
      const int a = i * around + j, b = i * around + (j + 1) % around;
      t.faces.push_back({a, b, a + around});
      t.faces.push_back({b, b + around, a + around});
    }
  return t;
}

std::vector<int> first_ring(const Tube& t) {
  std::vector<int> out;
  for (int j = 0; j < t.around; ++j) out.push_back(j);
  return out;
}

}  // namespace

// Along a straight tube the distance from the first ring is the distance along the axis (the
// tube's generators are mesh edges), so each ring's centre is on the axis and its radius is r.
TEST(LimbRings, AStraightTubeIsReadAsItsAxisAndRadius) {
  std::vector<Vec> centres, normals;
  for (int i = 0; i <= 50; ++i)
    centres.push_back(Vec(0.01 * i, 0, 0)), normals.push_back(Vec::UnitX());
  const Tube t = tube(centres, normals, 0.04, 24);
  const std::vector<char> all(std::size_t(t.V.rows()), 1);
  const LimbRings rings(t.V, t.faces, all, first_ring(t));
  EXPECT_NEAR(rings.length(), 0.5, 1e-12);
  for (double d : {0.1, 0.25, 0.4}) {
    EXPECT_LT((rings.centre(d, 0.004) - Vec(d, 0, 0)).norm(), 1e-9) << d;
    EXPECT_NEAR(rings.radius(d, 0.004), 0.04, 1e-9) << d;
    EXPECT_NEAR(std::abs(rings.axis(d, 0.004).x()), 1.0, 1e-9) << d;
    EXPECT_EQ(rings.ring(d, 0.004).size(), 24u) << d;
  }
  // Vertices the limb leaves out are not reached: half the tube is half as long.
  std::vector<char> half(all.size(), 0);
  for (int v = 0; v < 26 * t.around; ++v) half[std::size_t(v)] = 1;
  EXPECT_NEAR(LimbRings(t.V, t.faces, half, first_ring(t)).length(), 0.25, 1e-12);
}

// Bent at a right angle: past the bend the rings follow the second leg, where horizontal slices
// of the first leg's direction would cut it lengthwise.
TEST(LimbRings, ABentTubeIsFollowedPastTheBend) {
  std::vector<Vec> centres, normals;
  for (int i = 0; i <= 30; ++i)
    centres.push_back(Vec(0.01 * i, 0, 0)), normals.push_back(Vec::UnitX());
  for (int i = 1; i <= 30; ++i)
    centres.push_back(Vec(0.3, -0.01 * i, 0)), normals.push_back(-Vec::UnitY());
  const Tube t = tube(centres, normals, 0.02, 24);
  const std::vector<char> all(std::size_t(t.V.rows()), 1);
  const LimbRings rings(t.V, t.faces, all, first_ring(t));
  // Two rings beyond the bend: about 0.3 + 0.2 along the path (the inner side of the bend is a
  // little shorter).
  const Vec c = rings.centre(rings.length() - 0.1, 0.004);
  EXPECT_NEAR(c.x(), 0.3, 0.01);
  EXPECT_LT(c.y(), -0.15);
  EXPECT_NEAR(std::abs(rings.axis(rings.length() - 0.1, 0.004).y()), 1.0, 0.02);
  EXPECT_NEAR(rings.radius(rings.length() - 0.1, 0.004), 0.02, 0.005);
}
