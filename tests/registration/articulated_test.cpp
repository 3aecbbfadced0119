// The articulated method: its body model (segment_fit.hpp) against the generator's ground truth,
// and the accuracy it is held to on the demo's poses and seeds.

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>

#include "articulated/segment_fit.hpp"
#include "pgm/error.hpp"
#include "registration/evaluate.hpp"
#include "registration/fusion.hpp"
#include "registration/registrar.hpp"
#include "registration/synth.hpp"

using namespace registration;

namespace {

// The fit's acceptance for the small body: 0.004 of the height as in the registrar, plus the
// larger vertex spacing of 6,000 vertices (distances are to the nearest vertex).
constexpr double kAccept = 0.012;

const synth::SyntheticBody& small_body(double height = 1.75) {
  static const synth::SyntheticBody b175 = synth::make_body({1.75, 6000});
  static const synth::SyntheticBody b190 = synth::make_body({1.90, 6000});
  return height == 1.75 ? b175 : b190;
}

// The fitter's inputs for one frame of `subject` against the template `body`, every CMU marker
// present, with the true rotations when `with_bones`.
struct FitWorld {
  Eigen::MatrixX3d Q, N;
  std::vector<std::vector<int>> members;
  std::vector<Eigen::Vector3d> z, truth;  // per marker (set order): frame and true offset point
  std::vector<const Eigen::Matrix3d*> bones;
  std::vector<std::optional<detail::JointPoint>> joints;
  BoneRotations rotations;
  std::unique_ptr<VertexIndex> nearest;

  FitWorld(const synth::SyntheticBody& body, const synth::SyntheticBody& subject,
           const std::string& pose, bool with_bones) {
    const MarkerSet& set = MarkerSet::cmu41();
    N = vertex_normals(body.mesh);
    Q = body.mesh.V + 0.012 * N;  // the same body shape, so the offset scales away below
    TriMesh points;
    points.V = Q;
    std::vector<int> rows(std::size_t(Q.rows()));
    for (std::size_t r = 0; r < rows.size(); ++r) rows[r] = int(r);
    nearest = std::make_unique<VertexIndex>(points, rows);
    const MotionFrame motion = synth::named_pose(subject, pose);
    synth::FrameOptions fo;
    fo.noise_sd = 0.0;
    fo.marker_offset = 0.012 * subject.height / body.height;
    const MarkerFrame frame = synth::make_frame(subject, motion, fo);
    rotations = bone_rotations(subject.skeleton, forward_kinematics(subject.skeleton, motion));
    for (std::size_t m = 0; m < set.size(); ++m) {
      z.push_back(frame.positions.col(frame.find(set.marker(int(m)))));
      truth.push_back(Q.row(body.marker_vertex.at(set.marker(int(m)))).transpose());
    }
    std::vector<const Eigen::Vector3d*> position;
    for (const auto& p : z) position.push_back(&p);
    for (std::size_t g = 0; g < set.segments().size(); ++g) {
      const SegmentDef& seg = set.segments()[g];
      members.push_back(seg.markers);
      bones.push_back(with_bones ? &rotations.at(seg.bone) : nullptr);
      std::optional<detail::JointPoint> joint;
      // Estimated joint centres (a marker moved "along" a direction, the shoulders) are left
      // out: the generator's skinning moves the acromion marker with the arm, so they are only
      // near the truth, and these tests check the exact model.
      if (seg.joint && seg.joint->from < 0)
        joint = detail::stand_in_joint(set, g, position, subject.height);
      joints.push_back(joint);
    }
  }
  detail::SegmentFitter fitter(double accept, double joint_weight = 1.0) const {
    detail::SegmentFitOptions o;
    o.accept = accept;
    o.joint_weight = joint_weight;
    std::vector<detail::FitSegment> segments;
    for (std::size_t g = 0; g < members.size(); ++g)
      segments.push_back(
          {MarkerSet::cmu41().segments()[g].parent, members[g], bones[g], joints[g]});
    return detail::SegmentFitter({Q, N, *nearest}, std::move(segments), z, o);
  }
  // The largest distance from a marker's mapped frame position to its true offset point, over
  // the segments but `skip`.
  double worst_error(const detail::SegmentFitter::Fit& fit, const std::string& skip = "") const {
    double worst = 0.0;
    for (std::size_t g = 0; g < members.size(); ++g) {
      if (MarkerSet::cmu41().segments()[g].name == skip) continue;
      if (!fit.maps[g]) {
        // Only a segment whose rotation is unknown may lack a map: no bone and two markers.
        EXPECT_TRUE(!bones[g] && members[g].size() < 3) << MarkerSet::cmu41().segments()[g].name;
        continue;
      }
      for (int m : members[g])
        worst = std::max(
            worst, ((*fit.maps[g])(z[std::size_t(m)], fit.scale) - truth[std::size_t(m)]).norm());
    }
    return worst;
  }
};

}  // namespace

TEST(SegmentFitter, MapsAPosedBodyBackOntoItsTemplate) {
  // Started from the truth shifted 20 mm forward: the skin pulls every segment back. The limit
  // is the generator's skinning (markers near joints do not move quite rigidly: up to 3.3 mm in
  // this pose) and the vertex spacing of the 6,000-vertex body (about 15 mm).
  const auto& b = small_body();
  const FitWorld w(b, b, "walk", true);
  std::vector<Eigen::Vector3d> start = w.truth;
  for (auto& x : start) x.z() += 0.02;
  const std::vector<char> all(w.members.size(), 1);
  const auto fit = w.fitter(kAccept).fit(start, 1.0, all, true);
  EXPECT_NEAR(fit.scale, 1.0, 0.01);
  EXPECT_LT(w.worst_error(fit), 0.008);
}

TEST(SegmentFitter, FindsTheScaleOfATallerSubject) {
  // A 1.90 m subject's markers on the 1.75 m template, the start 4% off: the search over the
  // scale finds 1.75 / 1.90 to within its quarter-per-cent step (and the rest follows).
  const FitWorld w(small_body(1.75), small_body(1.90), "arms_down", true);
  const std::vector<char> all(w.members.size(), 1);
  const double truth = 1.75 / 1.90;
  const auto fit = w.fitter(kAccept).fit(w.truth, truth * 1.04, all, true);
  EXPECT_NEAR(fit.scale, truth, 0.006 * truth);
  EXPECT_LT(w.worst_error(fit), 0.008);
}

TEST(SegmentFitter, JointsStopAForearmSlidingAlongItsAxis) {
  // The forearm's markers started 40 mm towards the hand: alone on a near-cylinder nothing
  // would bring them back; its joints with the upper arm (LELB) and the hand (LWRA, LWRB) do.
  const auto& b = small_body();
  const FitWorld w(b, b, "rest", true);
  const MarkerSet& set = MarkerSet::cmu41();
  std::vector<Eigen::Vector3d> start = w.truth;
  for (const char* m : {"LUPA", "LELB", "LFRM", "LWRA", "LWRB", "LFIN"})
    start[std::size_t(set.find(m))].x() += 0.04;
  const std::vector<char> all(w.members.size(), 1);
  EXPECT_LT(w.worst_error(w.fitter(kAccept).fit(start, 1.0, all, false)), 0.008);
  // Without the joints the forearm stays where it was put.
  EXPECT_GT(w.worst_error(w.fitter(kAccept, 0.0).fit(start, 1.0, all, false)), 0.02);
}

TEST(SegmentFitter, WithoutBonesFitsRotationsFromTheMarkers) {
  // No skeleton: a segment with a joint turns about it (a search near its parent's rotation,
  // pulled towards its current points, here the truth), one without by Kabsch on its points.
  const auto& b = small_body();
  const FitWorld w(b, b, "crouch", false);
  const std::vector<char> all(w.members.size(), 1);
  const auto fit = w.fitter(0.03).fit(w.truth, 1.0, all, false);
  // The crouch's pelvis is the least rigid segment (its front markers move with the thighs in
  // the generator's skinning, by 20 mm), so it is left out. The turn's last ICP steps go to the
  // nearest vertices, about 15 mm apart on this body: hence up to 20 mm (the right heel, whose
  // foot turns about an ankle that its shank's turn placed).
  EXPECT_LT(w.worst_error(fit, "pelvis"), 0.02);
}

namespace {

// The demo's cases (apps/mocapreg/demo_command.cpp) for one seed, registered in memory: the
// 1.75 m body in every pose and with three markers missing, and the 1.90 m body walking; frame k
// of a body has noise seed `seed + k`, the priors seed `seed`.
struct DemoRun {
  std::vector<std::pair<std::string, std::vector<double>>> errors;  // per case, mm
  std::vector<double> confidence, scored_errors;
};

const synth::SyntheticBody& demo_body(double height) {
  static const synth::SyntheticBody b175 = synth::make_body({1.75, 24000});
  static const synth::SyntheticBody b190 = synth::make_body({1.90, 24000});
  return height == 1.75 ? b175 : b190;
}

// Per placed marker, in r.markers' order.
std::vector<double> errors_mm(const synth::SyntheticBody& b, const Registration& r) {
  std::map<std::string, int> found;
  for (const auto& m : r.markers) found[m.name] = m.vertex;
  std::map<std::string, double> by_name;
  for (const auto& e : marker_errors(found, b.marker_vertex, b.mesh.V, b.height))
    by_name[e.name] = e.error_mm;
  std::vector<double> out;
  for (const auto& m : r.markers) out.push_back(by_name.at(m.name));
  return out;
}

DemoRun run_demo_poses(unsigned seed, const RegistrationOptions& options, bool skeleton) {
  struct Case {
    double height;
    std::string label, pose;
    std::vector<std::string> drop;
    unsigned k;
  };
  const std::vector<Case> cases{{1.75, "rest", "rest", {}, 0},
                                {1.75, "arms_raised", "arms_raised", {}, 1},
                                {1.75, "walk", "walk", {}, 2},
                                {1.75, "arms_down", "arms_down", {}, 3},
                                {1.75, "crouch", "crouch", {}, 4},
                                {1.75, "walk, 3 missing", "walk", {"LBHD", "RWRB", "LTOE"}, 5},
                                {1.90, "walk, 1.90 m", "walk", {}, 0}};
  DemoRun out;
  for (const Case& c : cases) {
    const auto& b = demo_body(c.height);
    const Registrar reg(b.mesh, vertices_of_groups(b.mesh, {}), MarkerSet::cmu41(),
                        synth::rough_priors(b, synth::default_prior_markers(), 0.010, 0.030, seed),
                        options);
    const MotionFrame pose = synth::named_pose(b, c.pose);
    synth::FrameOptions fo;
    fo.drop = c.drop;
    fo.seed = seed + c.k;
    const BoneRotations bones = bone_rotations(b.skeleton, forward_kinematics(b.skeleton, pose));
    const Registration r = reg.run(synth::make_frame(b, pose, fo), skeleton ? &bones : nullptr);
    const std::vector<double> e = errors_mm(b, r);
    for (std::size_t i = 0; i < e.size(); ++i) {
      out.confidence.push_back(r.markers[i].confidence);
      out.scored_errors.push_back(e[i]);
    }
    out.errors.emplace_back(c.label, e);
  }
  return out;
}

}  // namespace

TEST(ArticulatedDemo, MeetsTheTargetsOnTheDemoPoses) {
  // The method's bar, on the demo's seed and two more: median <= 15 mm, >= 85% within 20 mm, none
  // beyond 50 mm, and a confidence whose ROC area for "error > 30 mm" is at least 0.85.
  for (unsigned seed : {1u, 2u, 3u}) {
    const DemoRun run = run_demo_poses(seed, RegistrationOptions{}, true);
    std::vector<double> all;
    for (const auto& [label, e] : run.errors) {
      all.insert(all.end(), e.begin(), e.end());
      EXPECT_LE(summarise(e).max_mm, 50.0) << label << ", seed " << seed;
    }
    const ErrorSummary s = summarise(all);
    std::cout << "seed " << seed << ": median " << s.median_mm << " mm, " << 100 * s.within_20mm
              << "% within 20 mm, max " << s.max_mm << " mm\n"
              << describe_confidence(run.confidence, run.scored_errors);
    EXPECT_LE(s.median_mm, 15.0) << "seed " << seed;
    EXPECT_GE(s.within_20mm, 0.85) << "seed " << seed;
    std::vector<double> score;
    std::vector<bool> bad;
    for (std::size_t i = 0; i < run.confidence.size(); ++i) {
      score.push_back(1.0 - run.confidence[i]);
      bad.push_back(run.scored_errors[i] > 30.0);
    }
    const double auc = roc_auc(score, bad);
    if (!std::isnan(auc)) {  // nan: nothing over 30 mm to rank
      EXPECT_GE(auc, 0.85) << "seed " << seed;
    }
  }
}

TEST(ArticulatedDemo, FusesAWalkingTrialToTheTarget) {
  // --frames over a walk: every second frame of the demo's 24-frame gait cycle, fused.
  const auto& b = demo_body(1.75);
  const Registrar reg(b.mesh, vertices_of_groups(b.mesh, {}), MarkerSet::cmu41(),
                      synth::rough_priors(b));
  synth::FrameOptions fo;
  fo.seed = 101;
  const auto cycle = synth::walk_cycle(b, 24);
  const MarkerTrial trial = synth::make_trial(b, cycle, fo);
  std::vector<Registration> frames;
  for (std::size_t k = 0; k < cycle.size(); k += 2) {
    const BoneRotations bones =
        bone_rotations(b.skeleton, forward_kinematics(b.skeleton, cycle[k]));
    frames.push_back(reg.run(trial.frame(k), &bones));
  }
  const Registration fused = fuse_registrations(frames, b.mesh.V, 0.012 * reg.height());
  const ErrorSummary s = summarise(errors_mm(b, fused));
  EXPECT_EQ(s.count, 41u);
  EXPECT_LE(s.median_mm, 10.0);
  EXPECT_LE(s.max_mm, 50.0);
}

TEST(ArticulatedDemo, BeatsThePaperWithoutASkeleton) {
  // From the markers alone (no bone rotations) the articulated method is weaker but still
  // better than the paper's on the same cases.
  RegistrationOptions paper;
  paper.method = Method::Paper;
  const auto median = [](const DemoRun& run) {
    std::vector<double> all;
    for (const auto& [label, e] : run.errors) all.insert(all.end(), e.begin(), e.end());
    return summarise(all).median_mm;
  };
  const double ours = median(run_demo_poses(1, RegistrationOptions{}, false));
  const double theirs = median(run_demo_poses(1, paper, false));
  std::cout << "markers only: median " << ours << " mm (paper: " << theirs << " mm)\n";
  EXPECT_LT(ours, theirs);
}

TEST(ArticulatedDemo, NamesABoneTheSkeletonLacks) {
  const auto& b = small_body();
  const Registrar reg(b.mesh, vertices_of_groups(b.mesh, {}), MarkerSet::cmu41(),
                      synth::rough_priors(b));
  BoneRotations bones = bone_rotations(b.skeleton, forward_kinematics(b.skeleton, b.rest));
  bones.erase("lradius");
  try {
    reg.run(synth::make_frame(b, b.rest), &bones);
    ADD_FAILURE() << "no error";
  } catch (const pgm::Error& e) {
    EXPECT_NE(std::string(e.what()).find("lradius"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("left_forearm"), std::string::npos) << e.what();
  }
}
