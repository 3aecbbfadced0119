// Step-1 priors proposed from the mesh (mesh_priors.hpp), against the landmark rules on base.obj
// and its MakeHuman shapes, the generated body's marker vertices, and meshes that are no
// standing body.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>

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
// rules stand (README): the median, and the worst prior (the old body's waist markers, whose
// crotch sits lower against its hips than the other bodies': 57 mm; 18 mm at most on the median).
void expect_near_landmarks(const std::string& what, const std::map<std::string, double>& d) {
  std::vector<double> all;
  for (const auto& [name, m] : d) {
    all.push_back(m);
    EXPECT_LE(m, 0.060) << what << " " << name << "; all: " << listing(d);
  }
  std::sort(all.begin(), all.end());
  EXPECT_LE(all[all.size() / 2], 0.025) << what << "; all: " << listing(d);
  // The README's table comes from these lines (mm).
  std::printf("[ priors   ] %s: %s\n", what.c_str(), listing(d).c_str());
}

TEST(MeshPriors, FindTheLandmarksOnBaseObjAndItsShapes) {
  SKIP_WITHOUT_DATA(kRig);
  const PriorProposal p = propose_priors(base().mesh, base().body);
  EXPECT_EQ(p.up.name(), "+Y");
  EXPECT_EQ(p.front.name(), "+Z");
  EXPECT_EQ(p.priors.size(), 41u);  // every marker of the CMU set
  const auto on_base = distances(base().mesh.V, p, base().landmark_vertices());
  expect_near_landmarks("base.obj", on_base);
  // The 25 mm holds on base.obj itself (before the hip and knee came from the crotch and
  // the elbow from the upper arm's axis, its elbows were 31 mm off).
  for (const auto& [name, m] : on_base) EXPECT_LE(m, 0.025) << name;
  for (Half half : {Half::Development, Half::Test})
    for (const SubjectSpec& s : subjects(half)) {
      TriMesh shaped = base().mesh;
      shaped.V = shaped_vertices(base(), s);
      std::map<std::string, int> truth;
      for (const Landmark& l : cmu41_landmarks(shaped.V, base().body, base().rig))
        truth[l.marker] = l.vertex;
      expect_near_landmarks(s.name,
                            distances(shaped.V, propose_priors(shaped, base().body), truth));
    }
}

// base.obj as a whole carries MakeHuman's helper geometry (the tights below the crotch among it):
// no body, and the error says which groups there are.
TEST(MeshPriors, AMeshWithHelperGroupsSaysToChooseTheBody) {
  SKIP_WITHOUT_DATA(kRig);
  try {
    propose_priors(base().mesh, {});
    ADD_FAILURE() << "proposed on base.obj with its helper geometry";
  } catch (const pgm::Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("face groups (body, "), std::string::npos) << what;
    EXPECT_NE(what.find("only the body's group"), std::string::npos) << what;
  }
  // Chosen, it proposes (the test above); every vertex given as candidates is the whole, too.
  try {
    propose_priors(base().mesh, vertices_of_groups(base().mesh, {}));
    ADD_FAILURE() << "proposed on all of base.obj's vertices";
  } catch (const pgm::Error& e) {
    EXPECT_NE(std::string(e.what()).find("face groups"), std::string::npos) << e.what();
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
    // The generator puts its markers by rules of its own body (a T-pose), not base.obj's
    // landmarks: a looser bound, and for the back of the hand, which it puts at a fixed point,
    // looser still (37-52 mm). Measured: the arms' markers 0-25 mm (before the arm's lateral
    // side was swung with the arm, which a T-pose's arm left undefined: 60-110 mm).
    const auto d = distances(b.mesh.V, p, b.marker_vertex);
    EXPECT_EQ(d.size(), 41u);
    for (const auto& [name, m] : d)
      EXPECT_LE(m, name.ends_with("FIN") ? 0.06 : 0.05)
          << vertices << " " << name << "; all: " << listing(d);
    for (const char* arm : {"LUPA", "RUPA", "LELB", "RELB", "LFRM", "RFRM"})
      EXPECT_LE(d.at(arm), 0.03) << vertices << " " << arm << "; all: " << listing(d);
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
  // A body read in the wrong length unit (ten times too tall, or a tenth) is named as such.
  for (double times : {10.0, 0.1}) {
    TriMesh scaled = demo_body().mesh;
    scaled.V *= times;
    EXPECT_NE(error_of(scaled).find("check the mesh's length unit"), std::string::npos)
        << error_of(scaled);
  }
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

namespace {

// base.obj's body alone, as a mesh of its own without groups (other vertex ids than base.obj's:
// `kept[i]` is base.obj's id of vertex i).
TriMesh body_only(const TriMesh& mesh, const std::vector<int>& body, std::vector<int>& kept) {
  std::vector<int> index(std::size_t(mesh.num_vertices()), -1);
  kept = body;
  for (std::size_t i = 0; i < body.size(); ++i) index[std::size_t(body[i])] = int(i);
  TriMesh out;
  out.V.resize(Eigen::Index(body.size()), 3);
  for (std::size_t i = 0; i < body.size(); ++i) out.V.row(Eigen::Index(i)) = mesh.V.row(body[i]);
  std::vector<Eigen::Vector3i> faces;
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    Eigen::Vector3i t;
    for (int c = 0; c < 3; ++c) t[c] = index[std::size_t(mesh.F(f, c))];
    if (t.minCoeff() >= 0) faces.push_back(t);
  }
  out.F.resize(Eigen::Index(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f) out.F.row(Eigen::Index(f)) = faces[f].transpose();
  return out;
}

// Every triangle split in four at its edge midpoints (one new vertex per edge).
TriMesh subdivided(const TriMesh& m) {
  std::map<std::pair<int, int>, int> midpoint;
  std::vector<Eigen::Vector3d> V;
  for (Eigen::Index v = 0; v < m.num_vertices(); ++v) V.push_back(m.V.row(v).transpose());
  auto mid = [&](int a, int b) {
    const auto key = std::minmax(a, b);
    const auto [it, fresh] = midpoint.try_emplace(key, int(V.size()));
    if (fresh) V.push_back(0.5 * (V[std::size_t(a)] + V[std::size_t(b)]));
    return it->second;
  };
  std::vector<Eigen::Vector3i> F;
  for (Eigen::Index f = 0; f < m.num_faces(); ++f) {
    const int a = m.F(f, 0), b = m.F(f, 1), c = m.F(f, 2);
    const int ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
    F.insert(F.end(), {{a, ab, ca}, {ab, b, bc}, {ca, bc, c}, {ab, bc, ca}});
  }
  TriMesh out;
  out.V.resize(Eigen::Index(V.size()), 3);
  for (std::size_t v = 0; v < V.size(); ++v) out.V.row(Eigen::Index(v)) = V[v].transpose();
  out.F.resize(Eigen::Index(F.size()), 3);
  for (std::size_t f = 0; f < F.size(); ++f) out.F.row(Eigen::Index(f)) = F[f].transpose();
  return out;
}

// Vertex clustering on a grid of `cell` metres: each cell's vertices become their mean, faces
// that collapse are dropped (a crude decimation, as a scanner's or a game engine's LOD may be).
TriMesh decimated(const TriMesh& m, double cell) {
  std::map<std::array<long, 3>, int> cluster_of_cell;
  std::vector<int> cluster(std::size_t(m.num_vertices()));
  std::vector<Eigen::Vector3d> sum;
  std::vector<int> count;
  for (Eigen::Index v = 0; v < m.num_vertices(); ++v) {
    std::array<long, 3> key;
    for (int d = 0; d < 3; ++d) key[std::size_t(d)] = long(std::floor(m.V(v, d) / cell));
    const auto [it, fresh] = cluster_of_cell.try_emplace(key, int(sum.size()));
    if (fresh) {
      sum.emplace_back(Eigen::Vector3d::Zero());
      count.push_back(0);
    }
    cluster[std::size_t(v)] = it->second;
    sum[std::size_t(it->second)] += m.V.row(v).transpose();
    ++count[std::size_t(it->second)];
  }
  TriMesh out;
  out.V.resize(Eigen::Index(sum.size()), 3);
  for (std::size_t c = 0; c < sum.size(); ++c)
    out.V.row(Eigen::Index(c)) = (sum[c] / count[c]).transpose();
  std::vector<Eigen::Vector3i> F;
  for (Eigen::Index f = 0; f < m.num_faces(); ++f) {
    const Eigen::Vector3i t(cluster[std::size_t(m.F(f, 0))], cluster[std::size_t(m.F(f, 1))],
                            cluster[std::size_t(m.F(f, 2))]);
    if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) F.push_back(t);
  }
  out.F.resize(Eigen::Index(F.size()), 3);
  for (std::size_t f = 0; f < F.size(); ++f) out.F.row(Eigen::Index(f)) = F[f].transpose();
  return out;
}

// Each proposed prior's distance to its landmark's position on base.obj.
std::map<std::string, double> distances_to(const TriMesh& mesh, const PriorProposal& p) {
  std::map<std::string, double> d;
  for (const auto& [name, v] : base().landmark_vertices())
    if (const auto it = p.priors.find(name); it != p.priors.end())
      d[name] = (mesh.V.row(it->second) - base().mesh.V.row(v)).norm();
  return d;
}

}  // namespace

// The same body with other vertex ids: alone without groups, subdivided, decimated, and in
// millimetres through the reader's unit detection. The priors follow the surface, not the ids.
TEST(MeshPriors, OtherVertexIdsResolutionsAndUnits) {
  SKIP_WITHOUT_DATA(kRig);
  std::vector<int> kept;
  const TriMesh alone = body_only(base().mesh, base().body, kept);
  const PriorProposal p = propose_priors(alone, {});
  // Alone, the proposal is base.obj's own, vertex for vertex.
  const PriorProposal on_base = propose_priors(base().mesh, base().body);
  for (const auto& [name, v] : p.priors)
    EXPECT_EQ(kept[std::size_t(v)], on_base.priors.at(name)) << name;
  const TriMesh finer = subdivided(alone);
  expect_near_landmarks("subdivided", distances_to(finer, propose_priors(finer, {})));
  const TriMesh coarser = decimated(alone, 0.03);
  ASSERT_LT(coarser.num_vertices(), alone.num_vertices() / 2);
  const auto on_coarser = distances_to(coarser, propose_priors(coarser, {}));
  expect_near_landmarks("decimated", on_coarser);
  // Its arms' rings are at least an edge wide (1.2% of the height held too few vertices on it:
  // the wrist bar came out 56 mm off); every prior is within 35 mm (31 at most).
  for (const auto& [name, m] : on_coarser) EXPECT_LE(m, 0.035) << "decimated " << name;

  const auto dir = test_support::temp_dir("priors-mm");
  {
    std::ofstream obj(dir / "body_mm.obj");
    for (Eigen::Index v = 0; v < alone.num_vertices(); ++v)
      obj << "v " << 1000 * alone.V(v, 0) << ' ' << 1000 * alone.V(v, 1) << ' '
          << 1000 * alone.V(v, 2) << '\n';
    for (Eigen::Index f = 0; f < alone.num_faces(); ++f)
      obj << "f " << alone.F(f, 0) + 1 << ' ' << alone.F(f, 1) + 1 << ' ' << alone.F(f, 2) + 1
          << '\n';
  }
  const TriMesh mm = read_mesh(dir / "body_mm.obj");
  EXPECT_EQ(mm.file_unit, LengthUnit::Millimetre);
  const PriorProposal in_mm = propose_priors(mm, {});
  EXPECT_EQ(in_mm.priors, p.priors);
  std::filesystem::remove_all(dir);
}

// Priors a person gave, completed by the proposal for the markers they lack; nothing added where
// the mesh is no standing humanoid or where the given priors are not where the mesh puts them.
TEST(MeshPriors, CompletedPriorsAddOnlyWhatAgrees) {
  const TriMesh& m = demo_body().mesh;
  const PriorProposal p = propose_priors(m, {});
  const std::map<std::string, int> given{
      {"CLAV", p.priors.at("CLAV")}, {"LSHO", p.priors.at("LSHO")}, {"RKNE", p.priors.at("RKNE")}};
  const std::vector<std::string> known{"CLAV", "LSHO", "RKNE", "LWRA", "LANK", "NOTPROPOSED"};
  const CompletedPriors c = complete_priors(m, {}, given, known);
  EXPECT_EQ(c.added, (std::map<std::string, int>{{"LANK", p.priors.at("LANK")},
                                                 {"LWRA", p.priors.at("LWRA")}}));
  EXPECT_FALSE(c.added.count("CLAV"));  // a given prior stays the given one
  // From the proposal already made: the same.
  EXPECT_EQ(complete_priors_from(m, p, given, known).added, c.added);
  EXPECT_NE(c.note.find("2 markers"), std::string::npos) << c.note;

  // Left and right swapped in the given priors: they disagree, nothing is added.
  std::map<std::string, int> swapped = given;
  swapped["LSHO"] = p.priors.at("RSHO");
  swapped["RKNE"] = p.priors.at("LKNE");
  const CompletedPriors refused = complete_priors(m, {}, swapped, known);
  EXPECT_TRUE(refused.added.empty());
  EXPECT_NE(refused.note.find("another orientation"), std::string::npos) << refused.note;

  // No standing humanoid: the given priors alone, and the reason.
  const CompletedPriors none = complete_priors(sphere(30), {}, {{"CLAV", 0}}, known);
  EXPECT_TRUE(none.added.empty());
  EXPECT_NE(none.note.find("not a standing humanoid"), std::string::npos) << none.note;
}
