#pragma once
// Several frames of one trial registered apart and fused: a marker's vertex does not change over
// a trial, so each marker takes the medoid of its per-frame vertices.

#include <Eigen/Core>
#include <vector>

#include "registration/registration.hpp"

namespace registration {

// Per marker placed in at least one frame: the vertex whose summed template distance to the
// marker's vertices in the other frames is least (the first of equals), `spread` the median
// distance of the frames' vertices to it (metres), `frames` how many frames placed it, and
// `confidence` the mean of the frames' confidences (when they have one) times the share of
// frames within `agree` metres of the medoid. Other fields come from the first frame placing the
// marker; `missing` lists the markers no frame placed. Throws pgm::Error for no registrations.
Registration fuse_registrations(const std::vector<Registration>& frames, const Eigen::MatrixX3d& V,
                                double agree);

}  // namespace registration
