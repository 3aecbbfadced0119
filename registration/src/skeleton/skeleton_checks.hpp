#pragma once
// Consistency checks shared by forward kinematics and the ASF/AMC writers, so a skeleton or frame
// built in code fails with a clear message instead of reading out of bounds. Private.

#include <string_view>
#include <vector>

#include "registration/skeleton.hpp"

namespace registration {

// The dofs whose values a frame lists for bone b: the root's come from Skeleton::root_order.
inline const std::vector<Dof>& bone_dofs(const Skeleton& skeleton, std::size_t b) {
  return b == 0 ? skeleton.root_order : skeleton.bones[b].dofs;
}

// Throws pgm::Error (prefixed with `who`) unless bones[0] is the root, every other bone's parent
// comes before it, and the lengths, directions, axes and units are finite and sensible.
void check_skeleton(const Skeleton& skeleton, std::string_view who);

// Throws pgm::Error unless the frame has one entry per bone, each either empty (all zero) or with
// one value per dof.
void check_frame(const Skeleton& skeleton, const MotionFrame& frame, std::string_view who);

}  // namespace registration
