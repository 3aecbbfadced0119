// The body fit's hip joint centre from the waist markers (bodyfit/hip_centre.hpp): Harrington's
// regression in closed form, the mirrored front marker when one is missing, and the chest's front
// direction when both back markers are.

#include "bodyfit/hip_centre.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

using registration::detail::hip_centre;
using registration::detail::hip_from_waist;
using Vec = Eigen::Vector3d;

namespace {

// A subject facing +Y with the head at +Z (their left is -X): front waist markers 240 mm apart,
// back ones 100 mm behind and 90 mm apart, all 1 m up.
const Vec kLf(-0.12, 0.0, 1.0), kRf(0.12, 0.0, 1.0), kLb(-0.045, -0.1, 1.0), kRb(0.045, -0.1, 1.0);

void expect_near(const std::optional<Vec>& a, const Vec& b, double tol) {
  ASSERT_TRUE(a);
  EXPECT_LT((*a - b).norm(), tol) << a->transpose() << " vs " << b.transpose();
}

}  // namespace

TEST(HipCentre, IsHarringtonsRegressionInThePelvisFrame) {
  // PW = 240 mm: 43.52 mm behind the front markers' midpoint, 84.1 mm below, 86.5 mm to the side.
  const Vec back = 0.5 * (kLb + kRb);
  expect_near(hip_centre(kLf, kRf, back, true), Vec(-0.0865, -0.04352, 1.0 - 0.0841), 1e-12);
  expect_near(hip_centre(kLf, kRf, back, false), Vec(0.0865, -0.04352, 1.0 - 0.0841), 1e-12);
  // A pelvis turned in the lab gives the same centre turned with it.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Vec(1, 2, 3).normalized()).toRotationMatrix();
  expect_near(hip_centre(R * kLf, R * kRf, R * back, true),
              R * Vec(-0.0865, -0.04352, 1.0 - 0.0841), 1e-12);
  EXPECT_FALSE(hip_centre(kLf, kLf, back, true));               // no width
  EXPECT_FALSE(hip_centre(kLf, kRf, 0.5 * (kLf + kRf), true));  // no front
}

TEST(HipCentre, AMissingFrontMarkerIsMirroredAcrossTheBackMarkers) {
  for (bool left : {true, false}) {
    const auto full = hip_from_waist(&kLf, &kRf, &kLb, &kRb, left);
    ASSERT_TRUE(full);
    expect_near(hip_from_waist(&kLf, nullptr, &kLb, &kRb, left), *full, 1e-12);
    expect_near(hip_from_waist(nullptr, &kRf, &kLb, &kRb, left), *full, 1e-12);
    // One back marker is enough for the front direction when both front markers are there.
    expect_near(hip_from_waist(&kLf, &kRf, &kLb, nullptr, left), *full, 1e-12);
  }
  // Both back markers missing: the chest's front direction stands in for theirs. Level with the
  // pelvis it gives the same centre; a chest leaning 30 degrees forwards moves it by 2 sin(15)
  // times the centre's 95 mm from the front markers' midpoint in the sagittal plane.
  for (bool left : {true, false}) {
    const auto full = hip_from_waist(&kLf, &kRf, &kLb, &kRb, left);
    const Vec level(0.0, 0.3, 0.0), leaning(0.0, 0.3 * std::cos(0.5236), -0.3 * std::sin(0.5236));
    expect_near(hip_from_waist(&kLf, &kRf, nullptr, nullptr, left, &level), *full, 1e-12);
    const auto leant = hip_from_waist(&kLf, &kRf, nullptr, nullptr, left, &leaning);
    ASSERT_TRUE(leant);
    EXPECT_NEAR((*leant - *full).norm(), 2.0 * std::sin(0.2618) * std::hypot(0.04352, 0.0841),
                1e-6);
  }
  // Not enough markers: nothing, not a guess.
  EXPECT_FALSE(hip_from_waist(&kLf, nullptr, &kLb, nullptr, true));
  EXPECT_FALSE(hip_from_waist(&kLf, &kRf, nullptr, nullptr, true));
  EXPECT_FALSE(hip_from_waist(nullptr, nullptr, &kLb, &kRb, true));
  EXPECT_FALSE(hip_from_waist(&kLf, nullptr, &kLb, &kLb, true));  // back markers coincide
}
