#pragma once
// The rotation part of a Procrustes fit (Kabsch), the one place the registration computes it:
// the rotation fit of the rotation rule (prior.hpp), the rigid fits of the articulated method and
// the turn of a segment about its joint.

#include <Eigen/Core>
#include <optional>

namespace registration::detail {

// How kabsch_rotation evaluates M = U D V^T (H = U S V^T, D turning a reflection into a
// rotation): as that product, or as (V D U^T)^T. The two agree but for the last bits; the turn of
// a segment about its joint keeps the second, the order its results were set with.
enum class KabschProduct { Direct, Transposed };

// The rotation M minimising sum_i |M b_i - a_i|^2, given the cross-covariance H = sum_i a_i b_i^T
// of the pairs (centred, or taken about one common pivot). With `min_spread` > 0, nullopt when H
// is zero or its second singular value is below `min_spread` times its first: the points are
// (nearly) collinear, so the rotation about their line is free. With `min_spread` 0 any H gives
// a rotation.
std::optional<Eigen::Matrix3d> kabsch_rotation(const Eigen::Matrix3d& H, double min_spread,
                                               KabschProduct product = KabschProduct::Direct);

}  // namespace registration::detail
