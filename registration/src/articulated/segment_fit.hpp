#pragma once
// The body model of the articulated method (registrar.hpp): each segment of the marker set (a
// near-rigid group such as the forearm) as a rigid map from the frame onto the template, fitted
// to the skin. Markers sit off the skin along the normal, so the surface fitted to is the
// candidates moved out by the marker offset.
//
// A segment's rotation is its skeleton bone's, turned into the frame by G (skeleton -> frame
// axes, fitted on all segments at once); from the markers alone, the best turn about its joint
// with its parent, or Kabsch on its markers' current candidates where it has no joint. Its
// translation comes from ICP of all segments together: point to plane, so that a marker may slide
// along the skin, with each joint (a marker a segment shares with its parent, or an estimated
// joint centre, SegmentJoint) pulled to one template point by both maps, so that a forearm cannot
// slide along its axis on its own. The scale (template length per frame length) is searched for
// the least misfit, as step 1's estimate from rough priors is a few per cent off and a limb 0.8 m
// from the pelvis then lands 20-40 mm wrong.

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "registration/marker_set.hpp"
#include "registration/mesh.hpp"

namespace registration::detail {

// z goes to template_centre + s R^T (z - frame_centre): R the rotation (template -> frame axes),
// s the scale.
struct SegmentMap {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d template_centre = Eigen::Vector3d::Zero(), frame_centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d operator()(const Eigen::Vector3d& z, double scale) const {
    return template_centre + scale * (rotation.transpose() * (z - frame_centre));
  }
};

// Where a segment joins its parent when they share no marker (SegmentDef::joint), in the frame,
// and how strongly (a share of SegmentFitOptions::joint_weight): an estimated joint centre.
struct JointPoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double weight = 1.0;
};

// A segment's joint point in the frame (SegmentJoint), given each marker's frame position or
// nullptr when absent, and the body height in frame units; nullopt unless all its markers are
// there.
std::optional<JointPoint> joint_point(const SegmentJoint& joint,
                                      const std::vector<const Eigen::Vector3d*>& position,
                                      double height);

struct SegmentFitOptions {
  // A segment fits when its markers' RMS distance to the nearest candidates is at most this
  // (template units); otherwise it has no map. It includes half the vertex spacing or so.
  double accept = 0.0;
  double joint_weight = 1.0;  // a joint marker's pull, against one marker's surface fit (1)
  double scale_range = 0.08;  // the scale is searched within this fraction of the start
};

class SegmentFitter {
 public:
  // `surface`: the offset candidates (one row each) with their unit normals, and `nearest` an
  // index over exactly those rows (the mesh numbering of the index is the row). `members`: each
  // segment's markers as slots into `z`, the frame's positions. `bones`: per segment its bone's
  // rotation (rest -> frame, skeleton axes), or nullptr. `joint_points`: per segment its
  // JointPoint, or nullopt.
  // The references must outlive the fitter.
  SegmentFitter(const Eigen::MatrixX3d& surface, const Eigen::MatrixX3d& normals,
                const VertexIndex& nearest, const std::vector<SegmentDef>& segments,
                const std::vector<std::vector<int>>& members, const std::vector<Eigen::Vector3d>& z,
                const std::vector<const Eigen::Matrix3d*>& bones,
                const std::vector<std::optional<JointPoint>>& joint_points,
                SegmentFitOptions options);

  struct Fit {
    std::vector<std::optional<SegmentMap>> maps;  // per segment; nullopt when it does not fit
    std::vector<double> rms;  // per segment: its markers' RMS distance to the surface, or inf
    // per segment: how firmly the skin and the joints hold its translation, the smallest
    // eigenvalue of sum n n^T over its markers' normals plus joint_weight per joint, per marker
    // (0: it may slide freely one way, as a waist ring up and down)
    std::vector<double> hold;
    double scale = 1.0;
  };
  // The maps given each slot's current template point `x`. `use_for_rotation`: the segments
  // whose current points may fix G at the start (the trunk's before the limbs are trusted).
  // With `search_scale`, the scale is searched around `scale`; else it is kept.
  Fit fit(const std::vector<Eigen::Vector3d>& x, double scale,
          const std::vector<char>& use_for_rotation, bool search_scale) const;

 private:
  struct Active;
  double rms(const SegmentMap& map, const std::vector<int>& slots, double scale) const;
  SegmentMap local_fit(SegmentMap map, const std::vector<int>& slots, double scale) const;
  Eigen::Vector3d best_placement(const SegmentMap& map, const std::vector<int>& slots,
                                 double scale) const;
  std::optional<Eigen::Matrix3d> rotation_about(const Eigen::Vector3d& pivot_t,
                                                const Eigen::Vector3d& pivot_f,
                                                const std::vector<int>& slots,
                                                const std::vector<Eigen::Vector3d>& x,
                                                const Eigen::Matrix3d& parent, double scale) const;
  std::optional<Eigen::Matrix3d> fit_g(const std::vector<int>& segments,
                                       const std::vector<std::vector<Eigen::Vector3d>>& x) const;
  double joint_icp(Active& a, double scale) const;
  static Eigen::Vector3d gap(const Active& a, std::size_t joint, double scale);

  const Eigen::MatrixX3d& surface_;
  const Eigen::MatrixX3d& normals_;
  const VertexIndex& nearest_;
  const std::vector<SegmentDef>& segments_;
  const std::vector<std::vector<int>>& members_;
  const std::vector<Eigen::Vector3d>& z_;
  const std::vector<const Eigen::Matrix3d*>& bones_;
  const std::vector<std::optional<JointPoint>>& joint_points_;
  SegmentFitOptions options_;
};

}  // namespace registration::detail
