// Step-1 priors proposed from the mesh (mesh_priors.hpp), against the landmark rules on base.obj
// and its MakeHuman shapes, the generated body's marker vertices, and meshes that are no
// standing body.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "base_body.hpp"
#include "pgm/error.hpp"
#include "registration/mesh_priors.hpp"
#include "registration/subjects.hpp"
#include "registration/synth.hpp"
#include "test_support.hpp"

using namespace registration;

namespace {

constexpr const char* kRig = test_support::kMakeHumanRig;

const BaseBody& base() {
  return test_support::base_body();
}

// Each proposed prior's distance (metres) to the marker's reference vertex on V.
std::map<std::string, double> distances(const Eigen::MatrixX3d& V, const PriorProposal& p,
                                        const std::map<std::string, int>& reference) {
  std::map<std::string, double> d;
  for (const auto& [name, v] : p.priors)
    if (const auto it = reference.find(name); it != reference.end())
      d[name] = (V.row(v) - V.row(it->second)).norm();
  return d;
}

std::string listing(const std::map<std::string, double>& d) {
  std::string s;
  for (const auto& [name, m] : d) s += name + "=" + std::to_string(int(std::round(1000 * m))) + " ";
  return s;
}

TriMesh sphere(int n) {
  TriMesh m;
  m.V.resize(n * n, 3);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double th = M_PI * (i + 0.5) / n, ph = 2 * M_PI * j / n;
      m.V.row(i * n + j) << std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph);
    }
  m.F.resize(1, 3);
  m.F << 0, 1, 2;
  return m;
}

}  // namespace

// The target is every prior within 25 mm of its landmark; the bounds here are where the
// rules stand (README): the median, and the worst prior (a waist or knee marker on a shape whose
// proportions the height fractions miss).
void expect_near_landmarks(const std::string& what, const std::map<std::string, double>& d) {
  std::vector<double> all;
  for (const auto& [name, m] : d) {
    all.push_back(m);
    EXPECT_LE(m, 0.060) << what << " " << name << "; all: " << listing(d);
  }
  std::sort(all.begin(), all.end());
  EXPECT_LE(all[all.size() / 2], 0.030) << what << "; all: " << listing(d);
}

TEST(MeshPriors, FindTheLandmarksOnBaseObjAndItsShapes) {
  SKIP_WITHOUT_DATA(kRig);
  const PriorProposal p = propose_priors(base().mesh, base().body);
  EXPECT_EQ(p.up.name(), "+Y");
  EXPECT_EQ(p.front.name(), "+Z");
  EXPECT_EQ(p.priors.size(), 16u);
  expect_near_landmarks("base.obj", distances(base().mesh.V, p, base().landmark_vertices()));
  for (Half half : {Half::Development, Half::Test})
    for (const SubjectSpec& s : subjects(half)) {
      std::vector<std::pair<const ShapeTarget*, double>> targets;
      for (const auto& [stem, w] : s.targets) targets.push_back({&base().targets.at(stem), w});
      TriMesh shaped = base().mesh;
      shaped.V = apply_targets(base().mesh.V, targets);
      std::map<std::string, int> truth;
      for (const Landmark& l : cmu41_landmarks(shaped.V, base().body, base().rig))
        truth[l.marker] = l.vertex;
      expect_near_landmarks(s.name,
                            distances(shaped.V, propose_priors(shaped, base().body), truth));
    }
}

TEST(MeshPriors, TheGeneratedBodyAtTwoResolutions) {
  for (int vertices : {4000, 24000}) {
    synth::BodyOptions o;
    o.target_vertices = vertices;
    const synth::SyntheticBody b = synth::make_body(o);
    const PriorProposal p = propose_priors(b.mesh, {});
    EXPECT_EQ(p.up.name(), "+Y");
    EXPECT_EQ(p.front.name(), "+Z");
    // The generator puts its markers by its own rules, not base.obj's landmarks: a looser bound.
    const auto d = distances(b.mesh.V, p, b.marker_vertex);
    for (const auto& [name, m] : d)
      EXPECT_LE(m, 0.05) << vertices << " " << name << "; all: " << listing(d);
  }
}

namespace {

// The generated body turned by R about the origin.
TriMesh turned(const TriMesh& m, const Eigen::Matrix3d& R) {
  TriMesh out = m;
  out.V = (m.V * R.transpose()).eval();
  return out;
}

const synth::SyntheticBody& demo_body() {
  static const synth::SyntheticBody b = [] {
    synth::BodyOptions o;
    o.target_vertices = 4000;
    return synth::make_body(o);
  }();
  return b;
}

std::string error_of(const TriMesh& m, const PriorProposalOptions& o = {}) {
  try {
    propose_priors(m, {}, o);
  } catch (const pgm::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(MeshPriors, AZUpMeshGivesTheSameVertices) {
  const PriorProposal y_up = propose_priors(demo_body().mesh, {});
  // +90 degrees about X takes +Y to +Z and +Z (the front) to -Y.
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const PriorProposal z_up = propose_priors(turned(demo_body().mesh, R), {});
  EXPECT_EQ(z_up.up.name(), "+Z");
  EXPECT_EQ(z_up.front.name(), "-Y");
  EXPECT_EQ(z_up.priors, y_up.priors);
  EXPECT_TRUE(z_up.left.isApprox(Eigen::Vector3d::UnitX()));
}

TEST(MeshPriors, WhatIsNoStandingBodyIsAClearError) {
  EXPECT_NE(error_of(sphere(30)).find("not a standing humanoid"), std::string::npos);
  // Lying along X: refused unless the up axis is given.
  const Eigen::Matrix3d lie =
      Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();  // +Y to +X
  const TriMesh lying = turned(demo_body().mesh, lie);
  EXPECT_NE(error_of(lying).find("lies along +X"), std::string::npos) << error_of(lying);
  PriorProposalOptions given;
  given.up = signed_axis_from_string("+x");
  EXPECT_EQ(propose_priors(lying, {}, given).priors, propose_priors(demo_body().mesh, {}).priors);
  // Two bodies side by side: four legs.
  TriMesh two = demo_body().mesh;
  const Eigen::Index n = two.V.rows();
  two.V.conservativeResize(2 * n, 3);
  two.V.bottomRows(n) = demo_body().mesh.V.rowwise() + Eigen::RowVector3d(2.5, 0.0, 0.0);
  EXPECT_NE(error_of(two).find("standing humanoid"), std::string::npos) << error_of(two);
  // Up and front along one axis.
  PriorProposalOptions same;
  same.up = signed_axis_from_string("+Y");
  same.front = signed_axis_from_string("-Y");
  EXPECT_NE(error_of(demo_body().mesh, same).find("same axis"), std::string::npos);
  EXPECT_THROW(signed_axis_from_string("+W"), pgm::Error);
  EXPECT_THROW(signed_axis_from_string("YY"), pgm::Error);
}
