#pragma once
// The body model of the articulated method (articulated.hpp): each segment of the marker set (a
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

#include "fit/rigid_fit.hpp"
#include "registration/marker_set.hpp"

namespace registration::detail {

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

// Segment g's stand-in joint: its SegmentJoint's point where the frame has none of the markers
// the segment shares with its parent (position: per marker of `set`, nullptr when absent);
// nullopt where one of them is there, or without a joint or its markers.
std::optional<JointPoint> stand_in_joint(const MarkerSet& set, std::size_t g,
                                         const std::vector<const Eigen::Vector3d*>& position,
                                         double height);

// One segment as the fitter sees it.
struct FitSegment {
  int parent = -1;           // index of the parent segment (listed earlier), or -1
  std::vector<int> members;  // its markers present in the frame, as slots into the frame points
  const Eigen::Matrix3d* bone = nullptr;  // its bone's rotation (rest -> frame, skeleton axes),
                                          // borrowed, or nullptr
  std::optional<JointPoint> joint;        // its JointPoint, when it has one
};

struct SegmentFitOptions {
  // A segment fits when its markers' RMS distance to the nearest candidates is at most this
  // (template units); otherwise it has no map. It includes half the vertex spacing or so.
  double accept = 0.0;
  double joint_weight = 1.0;  // a joint marker's pull, against one marker's surface fit (1)
  double scale_range = 0.08;  // the scale is searched within this fraction of the start
};

class SegmentFitter {
 public:
  // `surface`: the offset candidates with their normals and index (borrowed: it must outlive the
  // fitter). `segments`: the marker set's, in its order (parents first). `z`: the frame's
  // positions, one per slot (borrowed too).
  SegmentFitter(const FitSurface& surface, std::vector<FitSegment> segments,
                const std::vector<Eigen::Vector3d>& z, SegmentFitOptions options);

  const std::vector<FitSegment>& segments() const { return segments_; }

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
  using Points = std::vector<std::vector<Eigen::Vector3d>>;  // per active segment, per marker
  std::optional<Eigen::Matrix3d> initial_g(const std::vector<Eigen::Vector3d>& x,
                                           const std::vector<char>& use_for_rotation) const;
  Active start_maps(const std::vector<Eigen::Vector3d>& x,
                    const std::vector<char>& use_for_rotation, double scale) const;
  std::optional<SegmentMap> start_map(std::size_t g, int pe, const std::vector<Eigen::Vector3d>& x,
                                      Active& act, double scale) const;
  std::vector<Eigen::Vector3d> add_joints(std::size_t g, std::size_t pe, Active& act) const;
  std::optional<Eigen::Matrix3d> start_rotation(const FitSegment& seg, int pe,
                                                const std::vector<Eigen::Vector3d>& at_frame,
                                                const std::vector<Eigen::Vector3d>& xs,
                                                const std::vector<Eigen::Vector3d>& zs,
                                                const Active& act, double scale) const;
  double search_scale(Active& act, double scale) const;
  Fit finish(const Active& act, double scale) const;
  SegmentMap local_fit(SegmentMap map, const std::vector<int>& slots, double scale) const;
  Eigen::Vector3d best_placement(const SegmentMap& map, const std::vector<int>& slots,
                                 double scale) const;
  std::optional<Eigen::Matrix3d> rotation_about(const Eigen::Vector3d& pivot_t,
                                                const Eigen::Vector3d& pivot_f,
                                                const std::vector<int>& slots,
                                                const std::vector<Eigen::Vector3d>& x,
                                                const Eigen::Matrix3d& parent, double scale) const;
  Eigen::Matrix3d grid_turn(const std::vector<Eigen::Vector3d>& a,
                            const std::vector<Eigen::Vector3d>& now, const Eigen::Vector3d& pivot_t,
                            const Eigen::Matrix3d& parent) const;
  std::optional<Eigen::Matrix3d> fit_g(const std::vector<int>& segments, const Points& x) const;
  double joint_icp(Active& act, double scale) const;
  void map_markers(const Active& act, double scale, Points& mapped) const;
  bool refit_g(Active& act, const std::vector<std::vector<int>>& target) const;
  void shift_step(Active& act, const Points& mapped, const std::vector<std::vector<int>>& target,
                  double scale) const;
  double misfit(const Active& act, const Points& mapped, double scale) const;
  static Eigen::Vector3d gap(const Active& act, std::size_t joint, double scale);

  FitSurface surface_;
  std::vector<FitSegment> segments_;
  const std::vector<Eigen::Vector3d>& z_;
  SegmentFitOptions options_;
};

}  // namespace registration::detail
