#include "registration/synth.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>

#include "pgm/error.hpp"
#include "registration/markers.hpp"
#include "registration/mesh.hpp"
#include "registration/skeleton.hpp"
#include "test_support.hpp"

using namespace registration;
using namespace registration::synth;

namespace {

// One 24K-vertex body for the tests that only read it (generating it takes about a second).
const SyntheticBody& body() {
  static const SyntheticBody b = make_body();
  return b;
}

Eigen::Vector3d vertex(const Eigen::MatrixX3d& V, int v) {
  return V.row(v).transpose();
}
Eigen::Vector3d marker(const SyntheticBody& b, const std::string& name) {
  return vertex(b.mesh.V, b.marker_vertex.at(name));
}
Eigen::Vector3d posed_marker(const SyntheticBody& b, const Eigen::MatrixX3d& V,
                             const std::string& name) {
  return vertex(V, b.marker_vertex.at(name));
}

// Independent topology check: undirected edges with the two directions they are used in.
struct EdgeUse {
  int forward = 0, backward = 0;
};
std::map<std::pair<int, int>, EdgeUse> edge_uses(const Eigen::MatrixX3i& F) {
  std::map<std::pair<int, int>, EdgeUse> uses;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = F(f, c), b = F(f, (c + 1) % 3);
      if (a < b)
        ++uses[{a, b}].forward;
      else
        ++uses[{b, a}].backward;
    }
  return uses;
}

double signed_volume(const TriMesh& m) {
  double six_v = 0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    six_v += vertex(m.V, m.F(f, 0)).dot(vertex(m.V, m.F(f, 1)).cross(vertex(m.V, m.F(f, 2))));
  return six_v / 6.0;
}

}  // namespace

TEST(SynthBody, VertexCountNearTarget) {
  const double n = static_cast<double>(body().mesh.num_vertices());
  EXPECT_NEAR(n, 24000.0, 2400.0);  // the brief's 10 %
  EXPECT_EQ(body().skin_bone.rows(), body().mesh.num_vertices());
  EXPECT_EQ(body().part.size(), static_cast<std::size_t>(body().mesh.num_vertices()));
}

TEST(SynthBody, ClosedOrientedManifoldOfGenusZero) {
  const TriMesh& m = body().mesh;
  const auto uses = edge_uses(m.F);
  std::size_t bad = 0;
  for (const auto& [edge, use] : uses)
    if (use.forward != 1 || use.backward != 1) ++bad;  // two triangles, opposite directions
  EXPECT_EQ(bad, 0u);
  std::vector<int> used(static_cast<std::size_t>(m.num_vertices()), 0);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int c = 0; c < 3; ++c) used[static_cast<std::size_t>(m.F(f, c))] = 1;
  EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0);
  // A closed connected surface of genus 0 (the arms and legs make no handles) has V - E + F = 2;
  // a pinched vertex or a second component would change it.
  const long euler = static_cast<long>(m.num_vertices()) - static_cast<long>(uses.size()) +
                     static_cast<long>(m.num_faces());
  EXPECT_EQ(euler, 2);
  // Outward orientation: a positive enclosed volume, about that of a person (65-90 litres).
  const double volume = signed_volume(m);
  EXPECT_GT(volume, 0.045);
  EXPECT_LT(volume, 0.11);
}

TEST(SynthBody, HeightFeetAndShape) {
  const auto& V = body().mesh.V;
  EXPECT_NEAR(V.col(1).maxCoeff() - V.col(1).minCoeff(), 1.75, 0.0175);
  EXPECT_NEAR(V.col(1).minCoeff(), 0.0, 1e-9);  // soles on the floor
  // The arm span stays below the height, so the bounding box's longest side is the height.
  EXPECT_NEAR(mesh_height(body().mesh), 1.75, 0.0175);
  EXPECT_GT(V.col(0).maxCoeff() - V.col(0).minCoeff(), 1.5);  // arms out: a T-pose
  // Left-right symmetric extents (the body is built symmetric).
  EXPECT_NEAR(V.col(0).maxCoeff(), -V.col(0).minCoeff(), 0.01);
  // The chest is wider than deep.
  double x_min = 1, x_max = -1, z_min = 1, z_max = -1;
  for (Eigen::Index v = 0; v < V.rows(); ++v)
    if (V(v, 1) > 1.2 && V(v, 1) < 1.3 && std::abs(V(v, 0)) < 0.25) {
      x_min = std::min(x_min, V(v, 0)), x_max = std::max(x_max, V(v, 0));
      z_min = std::min(z_min, V(v, 2)), z_max = std::max(z_max, V(v, 2));
    }
  EXPECT_GT(x_max - x_min, 1.3 * (z_max - z_min));
  // Feet point forward: they reach much further to the front (+Z) than behind.
  double foot_front = -1, foot_back = 1;
  for (Eigen::Index v = 0; v < V.rows(); ++v)
    if (body().part[static_cast<std::size_t>(v)] == BodyPart::LeftFoot)
      foot_front = std::max(foot_front, V(v, 2)), foot_back = std::min(foot_back, V(v, 2));
  EXPECT_GT(foot_front, 0.15);
  EXPECT_GT(foot_back, -0.12);
  // Every part has vertices; the head is on top and the hands at the ends of the arms.
  std::vector<int> count(kNumBodyParts, 0);
  for (BodyPart p : body().part) ++count[static_cast<std::size_t>(p)];
  for (int p = 0; p < kNumBodyParts; ++p)
    EXPECT_GT(count[static_cast<std::size_t>(p)], 100) << part_name(static_cast<BodyPart>(p));
  Eigen::Index top = 0, tip = 0;
  V.col(1).maxCoeff(&top);
  V.col(0).maxCoeff(&tip);
  EXPECT_EQ(body().part[static_cast<std::size_t>(top)], BodyPart::Head);
  EXPECT_EQ(body().part[static_cast<std::size_t>(tip)], BodyPart::LeftHand);
}

TEST(SynthBody, TallerBodyIsTheSameBodyScaled) {
  BodyOptions small{.height = 1.75, .target_vertices = 6000};
  BodyOptions tall{.height = 1.90, .target_vertices = 6000};
  const SyntheticBody a = make_body(small), b = make_body(tall);
  ASSERT_EQ(a.mesh.V.rows(), b.mesh.V.rows());
  EXPECT_TRUE(a.mesh.F == b.mesh.F);
  EXPECT_LT((a.mesh.V * (1.90 / 1.75) - b.mesh.V).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(b.mesh.V.col(1).maxCoeff(), 1.90, 1e-9);
  EXPECT_EQ(a.marker_vertex, b.marker_vertex);
  for (std::size_t i = 0; i < a.skeleton.bones.size(); ++i)
    EXPECT_NEAR(b.skeleton.bones[i].length, a.skeleton.bones[i].length * 1.90 / 1.75, 1e-12);
  EXPECT_NEAR(std::abs(a.mesh.num_vertices() - 6000.0), 0.0, 600.0);
}

TEST(SynthBody, SameMeshForOneAndTwoThreads) {
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);
  const SyntheticBody one = make_body({.height = 1.75, .target_vertices = 8000});
  omp_set_num_threads(2);
  const SyntheticBody two = make_body({.height = 1.75, .target_vertices = 8000});
  omp_set_num_threads(before);
  EXPECT_TRUE(one.mesh.V == two.mesh.V);  // bit for bit
  EXPECT_TRUE(one.mesh.F == two.mesh.F);
  EXPECT_TRUE(one.skin_weight == two.skin_weight);
  EXPECT_EQ(one.marker_vertex, two.marker_vertex);
}

TEST(SynthBody, SkeletonHasCmuBonesAndSitsInTheMesh) {
  const Skeleton& s = body().skeleton;
  for (const char* name :
       {"root",      "lhipjoint", "lfemur", "ltibia",    "lfoot",     "ltoes",     "rhipjoint",
        "rfemur",    "rtibia",    "rfoot",  "rtoes",     "lowerback", "upperback", "thorax",
        "lowerneck", "upperneck", "head",   "lclavicle", "lhumerus",  "lradius",   "lwrist",
        "lhand",     "lfingers",  "lthumb", "rclavicle", "rhumerus",  "rradius",   "rwrist",
        "rhand",     "rfingers",  "rthumb"})
    EXPECT_GE(s.find(name), 0) << name;
  EXPECT_EQ(s.bones.size(), 31u);
  const Pose rest = forward_kinematics(s, body().rest);
  // The pelvis at hip height, the head top near the top of the mesh, the left hand at +X.
  EXPECT_NEAR(rest.start[0].y(), 0.97, 0.03);
  EXPECT_GT(rest.end[static_cast<std::size_t>(s.find("head"))].y(), 1.65);
  EXPECT_GT(rest.end[static_cast<std::size_t>(s.find("lfingers"))].x(), 0.75);
  EXPECT_LT(rest.end[static_cast<std::size_t>(s.find("rfingers"))].x(), -0.75);
  EXPECT_GT(rest.end[static_cast<std::size_t>(s.find("ltoes"))].z(), 0.15);
  EXPECT_LT(rest.end[static_cast<std::size_t>(s.find("ltoes"))].y(), 0.05);
}

TEST(SynthBody, MarkersAtTheirLandmarks) {
  const SyntheticBody& b = body();
  ASSERT_EQ(b.marker_vertex.size(), 41u);
  std::set<int> distinct;
  for (const auto& [name, v] : b.marker_vertex) distinct.insert(v);
  EXPECT_EQ(distinct.size(), 41u);
  using P = BodyPart;
  // The part(s) each marker may land in (joint markers sit on either side of the joint).
  const std::map<std::string, std::vector<P>> expected{{"FHD", {P::Head}},
                                                       {"BHD", {P::Head}},
                                                       {"SHO", {P::Torso, P::LeftUpperArm}},
                                                       {"UPA", {P::LeftUpperArm}},
                                                       {"ELB", {P::LeftUpperArm, P::LeftForearm}},
                                                       {"FRM", {P::LeftForearm}},
                                                       {"WRA", {P::LeftForearm, P::LeftHand}},
                                                       {"WRB", {P::LeftForearm, P::LeftHand}},
                                                       {"FIN", {P::LeftHand}},
                                                       {"FWT", {P::Pelvis}},
                                                       {"BWT", {P::Pelvis}},
                                                       {"THI", {P::LeftThigh}},
                                                       {"KNE", {P::LeftThigh, P::LeftShank}},
                                                       {"SHN", {P::LeftShank}},
                                                       {"ANK", {P::LeftShank, P::LeftFoot}},
                                                       {"HEE", {P::LeftFoot}},
                                                       {"TOE", {P::LeftFoot}},
                                                       {"MT5", {P::LeftFoot}}};
  auto mirror = [](P p) {
    switch (p) {
      case P::LeftUpperArm:
        return P::RightUpperArm;
      case P::LeftForearm:
        return P::RightForearm;
      case P::LeftHand:
        return P::RightHand;
      case P::LeftThigh:
        return P::RightThigh;
      case P::LeftShank:
        return P::RightShank;
      case P::LeftFoot:
        return P::RightFoot;
      default:
        return p;
    }
  };
  for (const auto& [suffix, parts] : expected)
    for (const char side : {'L', 'R'}) {
      const std::string name = side + suffix;
      const P got = b.part[static_cast<std::size_t>(b.marker_vertex.at(name))];
      bool ok = false;
      for (P p : parts) ok = ok || (side == 'L' ? p : mirror(p)) == got;
      EXPECT_TRUE(ok) << name << " is on " << part_name(got);
      // Left markers on the subject's left (+X), right markers on the right.
      EXPECT_GT(side == 'L' ? marker(b, name).x() : -marker(b, name).x(), 0.02) << name;
    }
  for (const char* name : {"C7", "T10", "CLAV", "STRN", "RBAC"})
    EXPECT_EQ(b.part[static_cast<std::size_t>(b.marker_vertex.at(name))], P::Torso) << name;
  for (const char* name : {"C7", "T10", "CLAV", "STRN"})
    EXPECT_NEAR(marker(b, name).x(), 0.0, 0.012) << name;
  EXPECT_LT(marker(b, "RBAC").x(), -0.03);
  // Head markers above the shoulders; front markers in front of their back counterparts.
  const double shoulders = std::max(marker(b, "LSHO").y(), marker(b, "RSHO").y());
  for (const char* name : {"LFHD", "RFHD", "LBHD", "RBHD"})
    EXPECT_GT(marker(b, name).y(), shoulders + 0.1);
  // The head band as CMU's subjects wear it: the front markers over the temples, far apart.
  EXPECT_GT(marker(b, "LFHD").z(), marker(b, "LBHD").z() + 0.05);
  EXPECT_GT(marker(b, "LFHD").x() - marker(b, "RFHD").x(), 0.12);
  EXPECT_GT(marker(b, "LFHD").y(), marker(b, "LBHD").y() + 0.03);
  EXPECT_GT(marker(b, "CLAV").z(), marker(b, "C7").z() + 0.05);
  EXPECT_GT(marker(b, "STRN").z(), marker(b, "T10").z() + 0.1);
  EXPECT_GT(marker(b, "LFWT").z(), marker(b, "LBWT").z() + 0.1);
  EXPECT_GT(marker(b, "RFWT").z(), marker(b, "RBWT").z() + 0.1);
  EXPECT_LT(marker(b, "RBAC").z(), marker(b, "STRN").z() - 0.1);
  EXPECT_LT(marker(b, "C7").z(), 0.0);
  EXPECT_GT(marker(b, "CLAV").y(), marker(b, "STRN").y() + 0.1);
  for (const char side : {'L', 'R'}) {
    const std::string s(1, side);
    EXPECT_GT(marker(b, s + "TOE").z(), marker(b, s + "HEE").z() + 0.15);
    EXPECT_NEAR(marker(b, s + "TOE").y(), marker(b, s + "HEE").y(), 0.05);
    EXPECT_GT(marker(b, s + "SHN").z(), marker(b, s + "KNE").z());  // the shin is at the front
    EXPECT_GT(marker(b, s + "KNE").y(), marker(b, s + "ANK").y() + 0.3);
    EXPECT_GT(std::abs(marker(b, s + "WRA").z() - marker(b, s + "WRB").z()), 0.03);
    EXPECT_GT(marker(b, s + "WRA").z(), marker(b, s + "WRB").z());  // thumbs forward
  }
  // The deliberately asymmetric markers are at other heights than their twins.
  EXPECT_GT(std::abs(std::abs(marker(b, "RUPA").x()) - marker(b, "LUPA").x()), 0.025);
  EXPECT_GT(std::abs(marker(b, "RSHN").y() - marker(b, "LSHN").y()), 0.03);
}

TEST(SynthBody, SkinWeightsArePartitionsOfUnityAndSmooth) {
  const SyntheticBody& b = body();
  const int bones = static_cast<int>(b.skeleton.bones.size());
  for (Eigen::Index v = 0; v < b.skin_weight.rows(); ++v) {
    double sum = 0;
    for (int s = 0; s < 4; ++s) {
      const double w = b.skin_weight(v, s);
      const int bone = b.skin_bone(v, s);
      ASSERT_GE(w, 0.0);
      ASSERT_TRUE(bone >= 0 ? bone < bones : w == 0.0);
      sum += w;
    }
    ASSERT_NEAR(sum, 1.0, 1e-12);
  }
  // Smooth across joints: along any mesh edge (about 9 mm) no bone's weight jumps by 0.4.
  auto weight_of = [&](int v, int bone) {
    double w = 0;
    for (int s = 0; s < 4; ++s)
      if (b.skin_bone(v, s) == bone) w += b.skin_weight(v, s);
    return w;
  };
  double worst = 0;
  for (Eigen::Index f = 0; f < b.mesh.F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int u = b.mesh.F(f, c), w = b.mesh.F(f, (c + 1) % 3);
      for (int s = 0; s < 4; ++s) {
        const int bone = b.skin_bone(u, s);
        if (bone >= 0) worst = std::max(worst, std::abs(weight_of(u, bone) - weight_of(w, bone)));
      }
    }
  EXPECT_LT(worst, 0.4);
  // Some vertices really blend (a knee, an elbow): not rigid skinning.
  int blended = 0;
  for (Eigen::Index v = 0; v < b.skin_weight.rows(); ++v) blended += b.skin_weight(v, 0) < 0.8;
  EXPECT_GT(blended, 500);
}

TEST(SynthPose, RestIsTheTemplate) {
  const Eigen::MatrixX3d V = pose_vertices(body(), named_pose(body(), "rest"));
  EXPECT_LT((V - body().mesh.V).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(SynthPose, RigidSegmentsKeepTheirLength) {
  const SyntheticBody& b = body();
  auto dist = [&](const Eigen::MatrixX3d& V, const char* m1, const char* m2) {
    return (posed_marker(b, V, m1) - posed_marker(b, V, m2)).norm();
  };
  for (const auto& pose : pose_names()) {
    const Eigen::MatrixX3d V = pose_vertices(b, named_pose(b, pose));
    // A few mm: the markers are on one segment, and joint markers sit on the joint's axis.
    for (auto [m1, m2] : std::vector<std::pair<const char*, const char*>>{{"LKNE", "LANK"},
                                                                          {"RKNE", "RANK"},
                                                                          {"LSHO", "CLAV"},
                                                                          {"RSHO", "CLAV"},
                                                                          {"LFHD", "RBHD"},
                                                                          {"LELB", "LWRB"}})
      EXPECT_NEAR(dist(V, m1, m2), dist(b.mesh.V, m1, m2), 0.004) << pose << " " << m1 << "-" << m2;
    EXPECT_NEAR(V.col(1).minCoeff(), 0.0, 1e-9) << pose;  // standing on the floor
  }
}

TEST(SynthPose, PosesLookLikeTheirNames) {
  const SyntheticBody& b = body();
  const auto walk = pose_vertices(b, named_pose(b, "walk"));
  EXPECT_GT(posed_marker(b, walk, "LANK").z(), posed_marker(b, walk, "RANK").z() + 0.2);  // stride
  EXPECT_GT(posed_marker(b, walk, "RFIN").z(),
            posed_marker(b, walk, "LFIN").z() + 0.1);  // arms swing
  EXPECT_LT(posed_marker(b, walk, "LFIN").y(), 1.0);   // arms hang
  const auto down = pose_vertices(b, named_pose(b, "arms_down"));
  EXPECT_LT(posed_marker(b, down, "LFIN").y(), 0.95);
  EXPECT_LT(std::abs(posed_marker(b, down, "LFIN").x()), 0.35);
  const auto raised = pose_vertices(b, named_pose(b, "arms_raised"));
  EXPECT_GT(posed_marker(b, raised, "LFIN").y(), 1.8);
  EXPECT_GT(posed_marker(b, raised, "RFIN").y(), 1.8);
  const auto crouch = pose_vertices(b, named_pose(b, "crouch"));
  EXPECT_LT(crouch.col(1).maxCoeff(), 1.45);  // lower
  // Thighs forward and about level with the pelvis.
  EXPECT_GT(posed_marker(b, crouch, "LKNE").z(), posed_marker(b, crouch, "LBWT").z() + 0.35);
  EXPECT_LT(posed_marker(b, crouch, "LKNE").y(), posed_marker(b, crouch, "LFWT").y() + 0.1);
  EXPECT_THROW(named_pose(b, "moonwalk"), pgm::Error);
}

TEST(SynthPose, WalkCycleMovesForward) {
  const SyntheticBody& b = body();
  const auto cycle = walk_cycle(b, 8);
  ASSERT_EQ(cycle.size(), 8u);
  for (std::size_t i = 1; i < cycle.size(); ++i)
    EXPECT_GT(cycle[i][0][2], cycle[i - 1][0][2]);  // root TZ
  for (const auto& f : cycle) EXPECT_NEAR(pose_vertices(b, f).col(1).minCoeff(), 0.0, 1e-9);
  EXPECT_THROW(walk_cycle(b, 0), pgm::Error);
}

TEST(SynthFrame, MarkersSitOffsetOffThePosedSkin) {
  const SyntheticBody& b = body();
  const MotionFrame pose = named_pose(b, "walk");
  const TriMesh posed = posed_mesh(b, pose);
  const Eigen::MatrixX3d normals = vertex_normals(posed);
  FrameOptions exact;
  exact.noise_sd = 0.0;
  const MarkerFrame f = make_frame(b, pose, exact);
  ASSERT_EQ(f.names.size(), 41u);
  const Eigen::Isometry3d to_body = exact.lab.inverse();
  for (std::size_t m = 0; m < f.names.size(); ++m) {
    const int v = b.marker_vertex.at(f.names[m]);
    const Eigen::Vector3d p = to_body * f.positions.col(static_cast<Eigen::Index>(m));
    const Eigen::Vector3d off = p - vertex(posed.V, v);
    EXPECT_NEAR(off.norm(), 0.012, 1e-9) << f.names[m];
    EXPECT_NEAR(off.normalized().dot(vertex(normals, v)), 1.0, 1e-9);  // along the normal
    EXPECT_TRUE(f.valid[m]);
  }
  // With noise (1 mm per axis) the offset stays within 5 sd of 12 mm.
  const MarkerFrame noisy = make_frame(b, pose);
  double mean_error = 0;
  for (std::size_t m = 0; m < noisy.names.size(); ++m) {
    const Eigen::Vector3d p = to_body * noisy.positions.col(static_cast<Eigen::Index>(m));
    const double d = (p - vertex(posed.V, b.marker_vertex.at(noisy.names[m]))).norm();
    EXPECT_NEAR(d, 0.012, 0.005);
    mean_error += (noisy.positions.col(static_cast<Eigen::Index>(m)) -
                   f.positions.col(static_cast<Eigen::Index>(m)))
                      .norm();
  }
  mean_error /= 41.0;
  // The mean length of a 3-D Gaussian with sd 1 mm is 1.6 mm.
  EXPECT_NEAR(mean_error, 0.0016, 0.0006);
}

TEST(SynthFrame, DroppedMarkersAreInvalidAndLeaveOthersAlone) {
  const SyntheticBody& b = body();
  const MotionFrame pose = named_pose(b, "arms_down");
  FrameOptions o;
  const MarkerFrame all = make_frame(b, pose, o);
  o.drop = {"RBAC", "LTOE"};
  const MarkerFrame some = make_frame(b, pose, o);
  for (std::size_t m = 0; m < some.names.size(); ++m) {
    const bool dropped = some.names[m] == "RBAC" || some.names[m] == "LTOE";
    EXPECT_EQ(some.valid[m] != 0, !dropped) << some.names[m];
    if (!dropped) {
      EXPECT_TRUE(some.positions.col(static_cast<Eigen::Index>(m)) ==
                  all.positions.col(static_cast<Eigen::Index>(m)));
    }
  }
  o.drop = {"NOSE"};
  EXPECT_THROW(make_frame(b, pose, o), pgm::Error);
}

TEST(SynthFrame, LabFrameIsZUpAndMoved) {
  const SyntheticBody& b = body();
  const MarkerFrame f = make_frame(b, named_pose(b, "rest"));
  auto at = [&](const char* name) { return Eigen::Vector3d(f.positions.col(f.find(name))); };
  // Up is Z: head markers about 1.6 m above the ankles, no height difference along X or Y.
  EXPECT_GT(at("LFHD").z() - at("LANK").z(), 1.45);
  EXPECT_NEAR(at("LFHD").z(), marker(b, "LFHD").y() + 0.012 * 0.5, 0.02);
  // The markers are not in the mesh's frame (yaw and translation applied).
  const Eigen::Vector3d left = at("LKNE") - at("RKNE");  // the subject's left, yawed by 30 deg
  EXPECT_NEAR(std::atan2(left.y(), left.x()) * 180 / M_PI, 30.0, 3.0);
  double far = 0;
  for (const auto& [name, v] : b.marker_vertex)
    far = std::max(far, (at(name.c_str()) - vertex(b.mesh.V, v)).norm());
  EXPECT_GT(far, 0.3);
}

TEST(SynthFrame, TrialForTheC3DWriter) {
  const SyntheticBody& b = body();
  const MarkerTrial t = make_trial(b, walk_cycle(b, 5), FrameOptions{}, 120.0, "synth");
  EXPECT_EQ(t.num_frames(), 5u);
  EXPECT_EQ(t.num_markers(), 41u);
  EXPECT_EQ(t.frame_rate, 120.0);
  EXPECT_EQ(t.labels[0], "synth:LFHD");
  EXPECT_EQ(t.find("RBAC"), 8);
  EXPECT_FALSE(t.frames[0] == t.frames[1]);  // different poses (and noise)
}

TEST(SynthPriors, WithinTheirErrorBandOnTheSamePart) {
  const SyntheticBody& b = body();
  const auto priors = rough_priors(b);
  ASSERT_EQ(priors.size(), default_prior_markers().size());
  for (const auto& [name, v] : priors) {
    const double d = (vertex(b.mesh.V, v) - marker(b, name)).norm();
    EXPECT_GE(d, 0.010) << name;
    EXPECT_LE(d, 0.030) << name;
    EXPECT_EQ(b.part[static_cast<std::size_t>(v)],
              b.part[static_cast<std::size_t>(b.marker_vertex.at(name))])
        << name;
  }
  EXPECT_EQ(rough_priors(b), priors);  // reproducible
  EXPECT_NE(rough_priors(b, default_prior_markers(), 0.010, 0.030, 2), priors);
  const auto wide = rough_priors(b, {"LFIN"}, 0.040, 0.050, 1);
  const double d = (vertex(b.mesh.V, wide.at("LFIN")) - marker(b, "LFIN")).norm();
  EXPECT_TRUE(d >= 0.040 && d <= 0.050);
  EXPECT_THROW(rough_priors(b, {"XYZ"}), pgm::Error);
  EXPECT_THROW(rough_priors(b, {"CLAV"}, 0.03, 0.01, 1), pgm::Error);
}

TEST(SynthBody, BadOptionsThrow) {
  EXPECT_THROW(make_body({.height = 0.1}), pgm::Error);
  EXPECT_THROW(make_body({.height = std::nan("")}), pgm::Error);
  EXPECT_THROW(make_body({.height = 1.75, .target_vertices = 10}), pgm::Error);
}

TEST(SynthCase, WritesEveryFile) {
  CaseOptions o;
  o.body.target_vertices = 5000;
  o.frames = 4;
  const Case c = make_case(o);
  const auto dir = test_support::temp_dir("synth-case");
  write_case(dir, c);
  for (const char* file :
       {"body.obj", "trial.c3d", "truth.json", "priors.json", "skeleton.asf", "motion.amc"})
    EXPECT_TRUE(std::filesystem::exists(dir / file)) << file;
  std::ifstream priors_in(dir / "priors.json");
  const auto priors = nlohmann::json::parse(priors_in);
  using MarkerVertices = std::map<std::string, int>;
  EXPECT_EQ(priors.get<MarkerVertices>(), c.priors);
  std::ifstream truth_in(dir / "truth.json");
  const auto truth = nlohmann::json::parse(truth_in);
  EXPECT_EQ(truth["markers"].get<MarkerVertices>(), c.body.marker_vertex);
  EXPECT_EQ(truth["vertex_part"].size(), static_cast<std::size_t>(c.body.mesh.num_vertices()));
  EXPECT_EQ(truth["parts"][static_cast<int>(BodyPart::LeftHand)], "left_hand");
  // The files read back with the project's readers.
  MeshReadOptions metres;
  metres.units = LengthUnit::Metre;
  const TriMesh mesh = read_mesh(dir / "body.obj", metres);
  EXPECT_EQ(mesh.num_vertices(), c.body.mesh.num_vertices());
  EXPECT_EQ(mesh.num_faces(), c.body.mesh.num_faces());
  EXPECT_LT((mesh.V - c.body.mesh.V).cwiseAbs().maxCoeff(), 1e-5);
  const MarkerTrial trial = read_c3d(dir / "trial.c3d");
  EXPECT_EQ(trial.num_frames(), 4u);
  EXPECT_EQ(trial.num_markers(), 41u);
  EXPECT_LT((trial.frames[2] - c.trial.frames[2]).cwiseAbs().maxCoeff(), 1e-4);
  const Skeleton skeleton = read_asf(dir / "skeleton.asf");
  const Motion motion = read_amc(dir / "motion.amc", skeleton);
  ASSERT_EQ(motion.frames.size(), 4u);
  // The written skeleton and motion pose the body as the originals do.
  const Pose a = forward_kinematics(c.body.skeleton, c.motion.frames[3]);
  const Pose b = forward_kinematics(skeleton, motion.frames[3]);
  for (std::size_t i = 0; i < a.end.size(); ++i) EXPECT_LT((a.end[i] - b.end[i]).norm(), 1e-4);
  std::filesystem::remove_all(dir);
}
