#pragma once
// The subject as the template's segments moved apart: each segment of the marker set (pelvis,
// chest, head, upper arm, forearm, hand, thigh, shank, foot) maps the frame onto the template by
// its own similarity x = e^sigma R (z - c) + d (a limb's inner segments also stretched along
// the bone, where a joint ends it at both ends), fitted jointly over the whole body by
// Gauss-Newton ICP:
//  - each marker lies one marker offset (a fitted length, shared by all markers) off the skin,
//    point to plane, with a small point-to-point share and a robust (Cauchy) weight;
//  - joints: where a segment meets its parent (a marker both carry, or a joint centre estimated
//    from the markers, e.g. the hip from the waist markers) both maps agree;
//  - a pose prior: a segment turns little against its parent unless the markers say so, which
//    holds what the markers leave free (a head band on a near-sphere, a limb about its axis),
//    robust in the bend (a deep knee bend is what the markers say);
//  - a proportions prior: a segment's scale stays near its parent's.
// The segments are started in tree order: the trunk from the prior markers' answers, each child
// by the best turn about its joint (an inner limb segment, a shank or a forearm, near the turn
// that lines it up with its parent, as the template's limbs are straight in its rest pose).

#include <Eigen/Core>
#include <vector>

#include "registration/marker_set.hpp"
#include "registration/surface.hpp"

namespace registration::detail {

// The fit's weights. The defaults were chosen on the development half of the subjects suite
// (subjects.hpp): MakeHuman's shapes and poses, none of the test half's.
struct BodyModelWeights {
  double marker_offset = 0.011;     // metres: the fitted offset starts here, pulled weakly to it
  double robust_scale = 0.02;       // metres: Cauchy scale of a marker's surface residual
  double point_share = 0.05;        // point-to-point share beside point to plane
  double joint_weight = 1.0;        // a joint's pull against one marker's surface fit
  double pose_weight = 0.05;        // metres of misfit per radian of bend against the parent
  double pose_bend_scale = 1.0;     // radians: the pose prior's Cauchy scale in the bend
  double scale_weight = 0.2;        // metres of misfit per unit of log-scale difference
  double stretch_weight = 0.05;     // metres of misfit per unit of a limb's log-stretch (0: none)
  double root_scale_weight = 0.2;   // the same for a root segment against the starting scale
  double offset_weight = 0.5;       // against the marker-offset's start
  double prior_pull = 0.3;          // towards the prior markers' answers (rough: 10-30 mm off)
  double turn_search_above = 0.02;  // a child whose markers sit this far off searches its turn
  double turn_price = 0.013;        // starting turns: metres of misfit per radian
  double start_pull = 0.3;          // starting turns: pull towards the paper's answers
  int straightened_turn_deg = 45;   // a straightened inner limb segment's turns: below this
  int iterations = 40;
};

// Where a segment meets its parent, in the frame.
struct FitJoint {
  int segment = -1, parent = -1;  // indices into the marker set's segments
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double weight = 1.0;
};

struct BodyFitInput {
  const CandidateSurface* surface = nullptr;
  const std::vector<SegmentDef>* segments = nullptr;
  std::vector<std::vector<int>> members;  // per segment: its present markers, as slots
  std::vector<Eigen::Vector3d> z;         // per slot: the frame position
  std::vector<int> start;                 // per slot: a candidate state to start from
  std::vector<char> trusted_start;        // per slot: its start is a prior-marker answer
  std::vector<FitJoint> joints;
  double scale = 1.0;  // template length per frame length, to start
};

struct SegmentSimilarity {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // frame -> template axes
  double log_scale = 0.0;
  // A stretch along the limb's axis (template axes; zero: none) beside the scale: a subject's
  // limb is longer or shorter for its girth than the template's.
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  double log_stretch = 0.0;
  Eigen::Vector3d frame_centre = Eigen::Vector3d::Zero(), template_centre = Eigen::Vector3d::Zero();
  // The linear part, after the rotation: e^log_scale (I + (e^log_stretch - 1) axis axis^T).
  Eigen::Matrix3d linear() const {
    return std::exp(log_scale) *
           (Eigen::Matrix3d::Identity() + (std::exp(log_stretch) - 1.0) * axis * axis.transpose());
  }
  Eigen::Vector3d operator()(const Eigen::Vector3d& z) const {
    return template_centre + linear() * (rotation * (z - frame_centre));
  }
};

struct BodyFit {
  std::vector<Eigen::Vector3d> y;  // per slot: the marker on the template (mean of its maps)
  std::vector<double> residual;    // per slot: its worst point-to-plane residual (metres)
  std::vector<double> joint_gap;   // per slot: the largest gap of a joint of its segments
  double offset = 0.0;             // the fitted marker offset (template metres)
  int iterations = 0;
};

BodyFit fit_body(const BodyFitInput& in, const BodyModelWeights& weights);

}  // namespace registration::detail
