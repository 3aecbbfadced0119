// MakeHuman's rig and target readers and the linear-blend posing, on small files written here.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>

#include "pgm/error.hpp"
#include "registration/makehuman.hpp"
#include "test_support.hpp"

using namespace registration;

namespace {

void write(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

// Two bones: "root" (head at vertex 0) and its child "arm" (head at the mean of vertices 1, 2),
// listed child first; vertex 3 follows the arm, vertex 4 is shared half and half, vertex 5 has
// no weight.
struct SmallRig {
  std::filesystem::path dir = test_support::temp_dir("mhrig");
  std::filesystem::path skel = dir / "rig.mhskel", weights = dir / "rig.mhw";
  SmallRig() {
    write(skel, R"({"bones": {
      "arm": {"head": "arm_h", "tail": "arm_t", "parent": "root"},
      "root": {"head": "root_h", "tail": "arm_h", "parent": null}},
      "joints": {"root_h": [0], "arm_h": [1, 2], "arm_t": [3]}})");
    write(weights, R"({"weights": {"root": [[0, 1.0], [1, 1], [2, 1], [4, 0.5]],
                                   "arm": [[3, 2.0], [4, 0.5]]}})");
  }
};

Eigen::MatrixX3d six_vertices() {
  Eigen::MatrixX3d V(6, 3);
  V << 0, 0, 0, 1, 1, 0, 1, -1, 0, 2, 0, 0, 1.5, 0, 0, 5, 5, 5;
  return V;
}

}  // namespace

TEST(MakeHumanRig, ReadsBonesParentsFirstWithWeights) {
  const SmallRig files;
  const MakeHumanRig rig = read_makehuman_rig(files.skel, files.weights, 6);
  ASSERT_EQ(rig.bones.size(), 2u);
  EXPECT_EQ(rig.bones[0].name, "root");
  EXPECT_EQ(rig.bones[0].parent, -1);
  EXPECT_EQ(rig.find("arm"), 1);
  EXPECT_EQ(rig.bones[1].parent, 0);
  EXPECT_EQ(rig.find("leg"), -1);
  EXPECT_TRUE(rig.head(six_vertices(), 1).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_EQ(rig.bones[1].weights.size(), 2u);
}

TEST(MakeHumanRig, RejectsBadFilesNamingThem) {
  const SmallRig files;
  const auto expect_error = [&](const std::string& skel, const std::string& needle) {
    write(files.skel, skel);
    try {
      read_makehuman_rig(files.skel, files.weights, 6);
      ADD_FAILURE() << "no error for " << needle;
    } catch (const pgm::ParseError& e) {
      EXPECT_NE(std::string(e.what()).find(files.skel.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error("{\"bones\": {", "not valid JSON");
  expect_error(
      R"({"bones": {"a": {"head": "h", "tail": "h", "parent": "zz"}}, "joints": {"h": [0]}})",
      "unknown parent");
  expect_error(R"({"bones": {"a": {"head": "h", "tail": "h", "parent": "b"},
                             "b": {"head": "h", "tail": "h", "parent": "a"}},
                   "joints": {"h": [0]}})",
               "cycle");
  expect_error(R"({"bones": {"a": {"head": "h", "tail": "h"}}, "joints": {"h": [6]}})",
               "not an id below 6");
  expect_error(R"({"bones": {"a": {"head": "x", "tail": "h"}}, "joints": {"h": [0]}})",
               "unknown joint");
}

TEST(MakeHumanRig, RejectsWeightsForUnknownBones) {
  const SmallRig files;
  write(files.weights, R"({"weights": {"leg": [[0, 1.0]]}})");
  EXPECT_THROW(read_makehuman_rig(files.skel, files.weights, 6), pgm::ParseError);
  write(files.weights, R"({"weights": {"arm": [[0, -1.0]]}})");
  EXPECT_THROW(read_makehuman_rig(files.skel, files.weights, 6), pgm::ParseError);
}

TEST(MakeHumanTarget, ReadsOffsetsInMetresAndAppliesThem) {
  const auto dir = test_support::temp_dir("mhtarget");
  write(dir / "t.target", "# a comment\n\n1 0.5 0 0\n3 0 -1 2  # trailing comment\n");
  const ShapeTarget t = read_makehuman_target(dir / "t.target", 6, 0.1);
  ASSERT_EQ(t.vertices, (std::vector<int>{1, 3}));
  EXPECT_TRUE(t.offsets[1].isApprox(Eigen::Vector3d(0, -0.1, 0.2)));
  const Eigen::MatrixX3d V = six_vertices();
  const Eigen::MatrixX3d shaped = apply_targets(V, {{&t, 2.0}});
  EXPECT_TRUE(shaped.row(1).isApprox(V.row(1) + Eigen::RowVector3d(0.1, 0, 0)));
  EXPECT_TRUE(shaped.row(3).isApprox(V.row(3) + Eigen::RowVector3d(0, -0.2, 0.4)));
  EXPECT_EQ(shaped.row(0), V.row(0));

  for (const std::string bad :
       {"1 0.5 0\n", "x 1 2 3\n", "9 0 0 0\n", "1 0 0 nan\n", "1 0 0 0 4\n"}) {
    write(dir / "bad.target", "0 0 0 0\n" + bad);
    try {
      read_makehuman_target(dir / "bad.target", 6, 0.1);
      ADD_FAILURE() << "no error for " << bad;
    } catch (const pgm::ParseError& e) {
      EXPECT_EQ(e.line(), 2u) << e.what();
    }
  }
}

TEST(PoseBody, TurnsAChildAboutItsHeadAndBlendsSharedVertices) {
  const SmallRig files;
  const MakeHumanRig rig = read_makehuman_rig(files.skel, files.weights, 6);
  const Eigen::MatrixX3d V = six_vertices();
  EXPECT_TRUE(pose_body(V, rig, {}).isApprox(V));
  // The arm turns 90 degrees about +Z at its head (1, 0, 0): vertex 3 at (2, 0, 0) goes to
  // (1, 1, 0); vertex 4, half on each bone, to the mean of (1.5, 0, 0) and (1, 0.5, 0).
  const Eigen::MatrixX3d P = pose_body(V, rig, {{"arm", Eigen::Vector3d(0, 0, M_PI / 2)}});
  EXPECT_TRUE(P.row(3).isApprox(Eigen::RowVector3d(1, 1, 0), 1e-12));
  EXPECT_TRUE(P.row(4).isApprox(Eigen::RowVector3d(1.25, 0.25, 0), 1e-12));
  EXPECT_EQ(P.row(0), V.row(0));
  EXPECT_EQ(P.row(5), V.row(5));  // no weight: follows the root, which did not move
  // A turn of the root carries the child with it.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::MatrixX3d Q = pose_body(V, rig, {{"root", Eigen::Vector3d(0, 0.3, 0)}});
  for (int v = 0; v < 6; ++v)
    EXPECT_TRUE(Q.row(v).transpose().isApprox(R * V.row(v).transpose(), 1e-12)) << v;
  EXPECT_THROW(pose_body(V, rig, {{"leg", Eigen::Vector3d(0, 0, 1)}}), pgm::Error);
}
