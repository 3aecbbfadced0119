#pragma once
// The hip joint centre from the waist markers, for the body fit's thigh joints: without one a
// thigh has nothing to turn about.

#include <Eigen/Core>
#include <optional>

namespace registration::detail {

// Harrington 2007 (pelvis width only; PW the distance between the front waist markers, taken as
// the ASIS): from their midpoint, -0.138 PW - 10.4 mm forwards, -0.305 PW - 10.9 mm up and
// +-(0.33 PW + 7.3 mm) sideways. `back`: the mean of the back waist markers there are, for the
// front direction. Lengths in metres; nullopt for coincident markers.
std::optional<Eigen::Vector3d> hip_centre(const Eigen::Vector3d& lfwt, const Eigen::Vector3d& rfwt,
                                          const Eigen::Vector3d& back, bool left);

// The same from the waist markers there are (null: missing): both front ones and a back one or,
// with one front marker missing and both back ones, that marker as the other's mirror image
// across the mid-plane between the back markers (a pelvis is near symmetric). With both back
// ones missing (a subject sitting back against a chair), `front`, a direction towards the
// body's front (the chest's, from its back markers to its front ones), stands in for theirs.
std::optional<Eigen::Vector3d> hip_from_waist(const Eigen::Vector3d* lfwt,
                                              const Eigen::Vector3d* rfwt,
                                              const Eigen::Vector3d* lbwt,
                                              const Eigen::Vector3d* rbwt, bool left,
                                              const Eigen::Vector3d* front = nullptr);

}  // namespace registration::detail
