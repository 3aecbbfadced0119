#include "registration/registrar.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <random>

#include "pgm/error.hpp"
#include "registration/evaluate.hpp"
#include "registration/frame_choice.hpp"
#include "registration/fusion.hpp"
#include "registration/synth.hpp"

using namespace registration;

namespace {

// A small generated body (the registration is the same code at 24,000 vertices).
const synth::SyntheticBody& body(double height = 1.75) {
  static const synth::SyntheticBody b175 = synth::make_body({1.75, 3000});
  static const synth::SyntheticBody b190 = synth::make_body({1.90, 3000});
  return height == 1.75 ? b175 : b190;
}

std::map<std::string, int> true_priors(const synth::SyntheticBody& b) {
  std::map<std::string, int> p;
  for (const auto& m : synth::default_prior_markers()) p[m] = b.marker_vertex.at(m);
  return p;
}

std::vector<int> all_vertices(const TriMesh& mesh) {
  return vertices_of_groups(mesh, {});
}

// Markers exactly on their true vertices (no skin offset, no noise), moved rigidly to a lab frame.
MarkerFrame exact_frame(const synth::SyntheticBody& b, const std::string& pose = "rest") {
  synth::FrameOptions fo;
  fo.marker_offset = 0.0;
  fo.noise_sd = 0.0;
  return synth::make_frame(b, synth::named_pose(b, pose), fo);
}

// The paper's method as part 1 describes it (the default is the articulated method).
RegistrationOptions paper() {
  RegistrationOptions o;
  o.method = Method::Paper;
  return o;
}

}  // namespace

TEST(Registrar, ExactDataGivesTheTrueVertices) {
  // Markers that are a rigid motion of the true vertices, exact priors: every unary and every
  // pairwise term is maximal at the truth, and the rotation rule carries the priors over exactly,
  // so every marker must land on its true vertex and the scale must be 1.
  const auto& b = body();
  const Registrar reg(b.mesh, all_vertices(b.mesh), MarkerSet::cmu41(), true_priors(b), paper());
  const Registration r = reg.run(exact_frame(b));
  EXPECT_NEAR(r.scale, 1.0, 1e-12);
  ASSERT_EQ(r.markers.size(), 41u);
  for (const PlacedMarker& m : r.markers) {
    EXPECT_EQ(m.vertex, b.marker_vertex.at(m.name)) << m.name;
    EXPECT_EQ(m.prior_vertex, b.marker_vertex.at(m.name)) << m.name;
  }
  EXPECT_TRUE(r.missing.empty());
  EXPECT_NEAR(r.height, b.height, 0.01);
  EXPECT_NEAR(r.delta, 0.02 * r.height, 1e-12);
}

TEST(Registrar, ScaleIsTheBodyRatio) {
  // A 1.90 m subject on the 1.75 m template: the same body scaled, so s = 1.75 / 1.90 and the
  // answer is still exact.
  const Registrar reg(body().mesh, all_vertices(body().mesh), MarkerSet::cmu41(),
                      true_priors(body()), paper());
  const Registration r = reg.run(exact_frame(body(1.90)));
  EXPECT_NEAR(r.scale, 1.75 / 1.90, 1e-9);
  for (const PlacedMarker& m : r.markers) EXPECT_EQ(m.vertex, body().marker_vertex.at(m.name));
}

TEST(Registrar, SkeletonRotationsAtRestGiveTheSameAnswer) {
  const auto& b = body();
  const MarkerSet& set = MarkerSet::cmu41();
  const Registrar reg(b.mesh, all_vertices(b.mesh), set, true_priors(b), paper());
  const auto rotations = bone_rotations(b.skeleton, forward_kinematics(b.skeleton, b.rest));
  const Registration r = reg.run(exact_frame(b), &rotations);
  for (const PlacedMarker& m : r.markers) EXPECT_EQ(m.vertex, b.marker_vertex.at(m.name));
}

TEST(Registrar, SkeletonRotationsFollowBentLimbs) {
  // Arms down and a stride: one rotation per part from the skeleton moves the limbs' priors with
  // the pose; without it the arm markers' priors are rotated by their neighbours' fit only.
  const auto& b = body();
  const MarkerSet& set = MarkerSet::cmu41();
  const Registrar reg(b.mesh, all_vertices(b.mesh), set, synth::rough_priors(b), paper());
  const MotionFrame pose = synth::named_pose(b, "walk");
  const auto rotations = bone_rotations(b.skeleton, forward_kinematics(b.skeleton, pose));
  const MarkerFrame frame = synth::make_frame(b, pose);
  const auto errors = [&](const Registration& r) {
    std::map<std::string, int> found;
    for (const auto& m : r.markers) found[m.name] = m.vertex;
    return summarise(marker_errors(found, b.marker_vertex, b.mesh.V, b.height));
  };
  const ErrorSummary with = errors(reg.run(frame, &rotations));
  const ErrorSummary without = errors(reg.run(frame));
  std::cout << "walk: median " << with.median_mm << " mm with the skeleton, " << without.median_mm
            << " mm without\n";
  EXPECT_EQ(with.count, 41u);
  EXPECT_LT(with.median_mm, 40.0);
}

TEST(Registrar, StepsFollowTheMarkerSet) {
  const auto& b = body();
  const MarkerSet& set = MarkerSet::cmu41();
  const auto priors = true_priors(b);
  const Registration r =
      Registrar(b.mesh, all_vertices(b.mesh), set, priors, paper()).run(exact_frame(b));
  // Step 1: the prior markers, in the marker set's order; then each set step less the priors
  // (a step left empty is dropped).
  std::vector<std::vector<std::string>> expected(1);
  for (const auto& step : set.steps())
    for (int m : step)
      if (priors.count(set.marker(m))) expected[0].push_back(set.marker(m));
  for (const auto& step : set.steps()) {
    std::vector<std::string> later;
    for (int m : step)
      if (!priors.count(set.marker(m))) later.push_back(set.marker(m));
    if (!later.empty()) expected.push_back(later);
  }
  ASSERT_EQ(r.steps.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k)
    EXPECT_EQ(r.steps[k].markers, expected[k]) << "step " << k + 1;
  for (const PlacedMarker& m : r.markers) {
    const bool is_prior = priors.count(m.name) > 0;
    EXPECT_EQ(m.step == 1, is_prior) << m.name;
  }
  // Each step's tree touches each of its markers: edges = markers (one new edge per joining
  // node; step 1 has one fewer, its root).
  EXPECT_EQ(r.steps[0].edges, r.steps[0].markers.size() - 1);
  for (std::size_t k = 1; k < r.steps.size(); ++k)
    EXPECT_EQ(r.steps[k].edges, r.steps[k].markers.size());
}

TEST(Registrar, MissingMarkersAreSkippedAndReported) {
  const auto& b = body();
  synth::FrameOptions fo;
  fo.drop = {"LBHD", "RWRB", "LTOE"};
  const MarkerFrame frame = synth::make_frame(b, synth::named_pose(b, "rest"), fo);
  const Registration r =
      Registrar(b.mesh, all_vertices(b.mesh), MarkerSet::cmu41(), synth::rough_priors(b))
          .run(frame);
  EXPECT_EQ(r.markers.size(), 38u);
  std::vector<std::string> missing = r.missing;
  std::sort(missing.begin(), missing.end());
  EXPECT_EQ(missing, (std::vector<std::string>{"LBHD", "LTOE", "RWRB"}));
  EXPECT_EQ(r.find("LTOE"), nullptr);
  ASSERT_NE(r.find("RTOE"), nullptr);
}

TEST(Registrar, RestPoseWithRoughPriorsIsSane) {
  // The one bar for the paper's method: the rest pose within 30 mm median.
  const auto& b = body();
  const Registration r =
      Registrar(b.mesh, all_vertices(b.mesh), MarkerSet::cmu41(), synth::rough_priors(b), paper())
          .run(synth::make_frame(b, synth::named_pose(b, "rest")));
  std::map<std::string, int> found;
  for (const auto& m : r.markers) found[m.name] = m.vertex;
  const ErrorSummary s = summarise(marker_errors(found, b.marker_vertex, b.mesh.V, b.height));
  EXPECT_EQ(s.count, 41u);
  EXPECT_LT(s.median_mm, 30.0);
}

TEST(Registrar, RefusesASubjectOfImplausibleSize) {
  // Markers three times (and a third of) the mesh's size: a wrong length unit, not a person. All
  // three methods start from the paper's first step, which checks the scale.
  const auto& b = body();
  const Registrar reg(b.mesh, all_vertices(b.mesh), MarkerSet::cmu41(), true_priors(b));
  for (double factor : {3.0, 1.0 / 3.0}) {
    MarkerFrame f = exact_frame(b);
    f.positions *= factor;
    try {
      reg.run(f);
      ADD_FAILURE() << "registered markers " << factor << " times the mesh's size";
    } catch (const pgm::Error& e) {
      EXPECT_NE(std::string(e.what()).find("times the mesh's size"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("--mesh-units"), std::string::npos) << e.what();
    }
  }
  // Within half to twice: registered (a child on an adult's mesh).
  MarkerFrame f = exact_frame(b);
  f.positions *= 0.6;
  EXPECT_NEAR(reg.run(f).scale, 1 / 0.6, 1e-9);
}

TEST(Registrar, RejectsBadPriorsAndFrames) {
  const auto& b = body();
  const auto cand = all_vertices(b.mesh);
  const MarkerSet& set = MarkerSet::cmu41();
  auto priors = true_priors(b);
  auto with = [&](const std::string& name, int v) {
    auto p = priors;
    p[name] = v;
    return p;
  };
  EXPECT_THROW(Registrar(b.mesh, cand, set, with("NOPE", 1)), pgm::Error);
  EXPECT_THROW(Registrar(b.mesh, cand, set, with("CLAV", -1)), pgm::Error);
  EXPECT_THROW(Registrar(b.mesh, cand, set, with("CLAV", int(b.mesh.num_vertices()))), pgm::Error);
  std::vector<int> fewer(cand.begin() + 1, cand.end());
  EXPECT_THROW(Registrar(b.mesh, fewer, set, with("CLAV", cand[0])), pgm::Error);
  EXPECT_THROW(Registrar(b.mesh, cand, set, {{"CLAV", 1}, {"STRN", 2}}), pgm::Error);
  RegistrationOptions bad;
  bad.paper.delta_frac = 0.0;
  EXPECT_THROW(Registrar(b.mesh, cand, set, priors, bad), pgm::Error);
  RegistrationOptions pull;
  pull.bodyfit.start_pull = 1.5;
  EXPECT_THROW(Registrar(b.mesh, cand, set, priors, pull), pgm::Error);
  try {
    Registrar(b.mesh, cand, set, with("NOPE", 1));
  } catch (const pgm::Error& e) {
    EXPECT_NE(std::string(e.what()).find("NOPE"), std::string::npos) << e.what();
  }
  // A frame where too few prior markers are seen.
  synth::FrameOptions fo;
  for (const auto& m : synth::default_prior_markers())
    if (m != "CLAV" && m != "STRN") fo.drop.push_back(m);
  const Registrar reg(b.mesh, cand, set, priors);
  EXPECT_THROW(reg.run(synth::make_frame(b, synth::named_pose(b, "rest"), fo)), pgm::Error);
  // NaN positions count as missing, unknown names are ignored.
  MarkerFrame f = exact_frame(b);
  f.positions.col(f.find("RFIN")).setConstant(NAN);
  f.names.push_back("EXTRA");
  f.positions.conservativeResize(3, f.positions.cols() + 1);
  f.positions.col(f.positions.cols() - 1).setZero();
  f.valid.push_back(1);
  const Registration r = reg.run(f);
  EXPECT_EQ(r.missing, (std::vector<std::string>{"RFIN"}));
  EXPECT_EQ(r.ignored, (std::vector<std::string>{"EXTRA"}));
}

namespace {

// The tiny world of the brute-force test: two parts, six markers, twelve vertices.
const char* kTinySet = R"({"name": "tiny", "root_marker": "A1",
  "parts": [{"name": "a", "parent": null, "connecting": null, "markers": ["A1", "A2", "A3"]},
            {"name": "b", "parent": "a", "connecting": "B1", "markers": ["B1", "B2", "B3"]}],
  "steps": [["A1", "A2", "A3", "B1"], ["B2", "B3"]]})";

}  // namespace

TEST(Registrar, EachStepIsTheBruteForceMapOfEquations1And2) {
  // Everything written out again, independently: the body-tree distances of this set (one
  // part: straight; across: through B1), the scale, Prim's tree from A1, eq. 1 and eq. 2, and an
  // exhaustive search over every assignment of the step's markers to the 12 vertices.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  TriMesh mesh;
  const int nv = 12;
  mesh.V.resize(nv, 3);
  for (int v = 0; v < nv; ++v) mesh.V.row(v) = Eigen::RowVector3d(u(rng), 2.0 * u(rng), u(rng));
  const MarkerSet set = MarkerSet::from_json(kTinySet, "tiny");
  const std::vector<std::string> names{"A1", "A2", "A3", "B1", "B2", "B3"};
  MarkerFrame frame;
  frame.names = names;
  frame.positions.resize(3, 6);
  for (int m = 0; m < 6; ++m) {
    const int v = int(rng() % nv);  // near some vertex, rotated and shifted a little
    frame.positions.col(m) = mesh.V.row(v).transpose() + Eigen::Vector3d(0.05 * u(rng), 1.0, 0.1);
  }
  frame.valid.assign(6, 1);
  const std::map<std::string, int> priors{{"A1", 0}, {"A2", 1}, {"A3", 2}, {"B1", 3}};
  RegistrationOptions opt = paper();
  opt.paper.sigma_frac = 0.3;  // wide, so the pairwise terms matter
  opt.paper.delta_frac = 0.1;
  std::vector<int> cand(nv);
  for (int v = 0; v < nv; ++v) cand[std::size_t(v)] = v;
  const Registration r = Registrar(mesh, cand, set, priors, opt).run(frame);

  const auto z = [&](int m) -> Eigen::Vector3d { return frame.positions.col(m); };
  const auto part = [](int m) { return m < 3 ? 0 : 1; };
  const int b1 = 3;
  // D between two markers given a position for each.
  const auto body_distance = [&](int a, int b, const auto& pos) {
    if (part(a) == part(b) || a == b1 || b == b1) return (pos(a) - pos(b)).norm();
    return (pos(a) - pos(b1)).norm() + (pos(b1) - pos(b)).norm();
  };
  // Height: the longest side of the vertices' bounding box.
  const double h_hi = (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).maxCoeff();
  const double height = h_hi, sigma = 0.3 * height, delta = 0.1 * height;
  EXPECT_NEAR(r.height, height, 1e-12);

  // Scale over the step-1 pairs.
  const auto prior_pos = [&](int m) -> Eigen::Vector3d {
    return mesh.V.row(priors.at(names[std::size_t(m)])).transpose();
  };
  double mesh_sum = 0, marker_sum = 0;
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b) {
      mesh_sum += body_distance(a, b, prior_pos);
      marker_sum += body_distance(a, b, z);
    }
  const double s = mesh_sum / marker_sum;
  EXPECT_NEAR(r.scale, s, 1e-12);

  // Prim over markers in `nodes` (the first `fixed` keep the previous tree's edges).
  std::vector<std::pair<int, int>> edges;
  std::vector<int> in_tree{0};
  const auto grow = [&](const std::vector<int>& nodes) {
    std::vector<int> out;
    for (int m : nodes)
      if (std::find(in_tree.begin(), in_tree.end(), m) == in_tree.end()) out.push_back(m);
    while (!out.empty()) {
      double best = INFINITY;
      int bu = -1, bv = -1;
      for (int v : out)
        for (int t : in_tree) {
          const double w = body_distance(t, v, z);
          if (w < best) best = w, bu = t, bv = v;
        }
      edges.emplace_back(bu, bv);
      in_tree.push_back(bv);
      out.erase(std::find(out.begin(), out.end(), bv));
    }
  };

  std::map<int, int> found;  // marker -> vertex
  for (const std::vector<int>& step : {std::vector<int>{0, 1, 2, 3}, std::vector<int>{4, 5}}) {
    std::vector<int> nodes = in_tree;
    nodes.insert(nodes.end(), step.begin(), step.end());
    grow(nodes);
    // O_k as the registrar chose them (the rotation rule has its own tests).
    std::map<int, int> o;
    for (int m : step) o[m] = r.find(names[std::size_t(m)])->prior_vertex;
    for (int m : {0, 1, 2, 3})
      if (std::find(step.begin(), step.end(), m) != step.end()) {
        EXPECT_EQ(o[m], priors.at(names[std::size_t(m)]));
      }
    double best = -INFINITY;
    std::map<int, int> best_assignment;
    std::vector<int> c(step.size(), 0);
    const auto score = [&](const std::map<int, int>& at) {
      double total = 0.0;
      for (int m : step) {
        const double d = (mesh.V.row(at.at(m)) - mesh.V.row(o[m])).norm();
        total += -d * d / (2 * sigma * sigma);
      }
      const auto x = [&](int m) -> Eigen::Vector3d { return mesh.V.row(at.at(m)).transpose(); };
      for (const auto& [a, b] : edges) {
        if (!at.count(a) || !at.count(b)) continue;
        const double e = s * body_distance(a, b, z) - body_distance(a, b, x);
        total += -e * e / (2 * delta * delta);
      }
      return total;
    };
    for (;;) {
      std::map<int, int> at = found;
      for (std::size_t k = 0; k < step.size(); ++k) at[step[k]] = c[k];
      const double sc = score(at);
      if (sc > best) best = sc, best_assignment = at;
      std::size_t k = 0;
      while (k < c.size() && ++c[k] == nv) c[k++] = 0;
      if (k == c.size()) break;
    }
    std::map<int, int> got = found;
    for (int m : step) got[m] = r.find(names[std::size_t(m)])->vertex;
    EXPECT_NEAR(score(got), best, 1e-9 * (1.0 + std::abs(best)));
    found = got;
  }
}

TEST(FrameChoice, PicksTheLeastBentFrame) {
  const auto& b = body();
  MarkerTrial trial;
  for (const std::string pose : {"crouch", "walk", "rest", "arms_down"}) {
    const MarkerFrame f = synth::make_frame(b, synth::named_pose(b, pose));
    trial.names = f.names;
    trial.frames.push_back(f.positions);
    trial.valid.push_back(f.valid);
  }
  const MarkerSet& set = MarkerSet::cmu41();
  EXPECT_EQ(least_flexion_frame(trial, set), 2u);
  EXPECT_GT(limb_flexion(trial, 0, set), limb_flexion(trial, 2, set));
  // Near straight: the landmarks are on the skin, not on the joint axes (~10 degrees a limb).
  EXPECT_LT(limb_flexion(trial, 2, set), 1.0);
  // With the rest frame's elbow marker missing the next best is chosen.
  trial.valid[2][std::size_t(trial.find("LELB"))] = 0;
  EXPECT_LT(limb_flexion(trial, 2, set), 0.0);
  EXPECT_NE(least_flexion_frame(trial, set), 2u);
}

TEST(FrameChoice, DiverseFramesSpreadOverThePoses) {
  const auto& b = body();
  MarkerTrial trial;
  for (const std::string pose : {"rest", "rest", "crouch", "rest", "walk", "crouch"}) {
    const MarkerFrame f = synth::make_frame(b, synth::named_pose(b, pose));
    trial.names = f.names;
    trial.frames.push_back(f.positions);
    trial.valid.push_back(f.valid);
  }
  const MarkerSet& set = MarkerSet::cmu41();
  // The least bent rest frame first, then the crouch farthest from it, then the walk; never a
  // frame twice, and no more than there are.
  EXPECT_EQ(diverse_frames(trial, set, 1), (std::vector<std::size_t>{0}));
  // (Both crouch frames are the same frame, so the first of them is taken.)
  EXPECT_EQ(diverse_frames(trial, set, 3), (std::vector<std::size_t>{0, 2, 4}));
  EXPECT_EQ(diverse_frames(trial, set, 99).size(), 6u);
  // Without limbs to compare: evenly spaced.
  const MarkerSet no_limbs =
      MarkerSet::from_json(R"({"parts": [{"name": "a", "markers": ["CLAV", "STRN", "C7"]}]})", "t");
  EXPECT_EQ(diverse_frames(trial, no_limbs, 3), (std::vector<std::size_t>{0, 2, 4}));
  EXPECT_THROW(diverse_frames(trial, set, 0), pgm::Error);
}

TEST(Registrar, ArticulatedKeepsAnExactAnswer) {
  // The truth is a fixed point of the articulated refinement: every segment fits exactly and
  // every fitted point sits on its true vertex (no skin offset in these frames).
  const auto& b = body();
  RegistrationOptions opt;
  opt.method = Method::Articulated;
  opt.articulated.marker_offset = 0.0;
  const Registrar reg(b.mesh, all_vertices(b.mesh), MarkerSet::cmu41(), true_priors(b), opt);
  const Registration r = reg.run(exact_frame(b));
  EXPECT_EQ(r.method, Method::Articulated);
  EXPECT_GE(r.fit_iterations, 1);
  for (const PlacedMarker& m : r.markers) {
    EXPECT_EQ(m.vertex, b.marker_vertex.at(m.name)) << m.name;
    EXPECT_GE(m.confidence, 0.0);
    EXPECT_LE(m.confidence, 1.0);
    EXPECT_GE(m.fit_residual, 0.0);
  }
}

TEST(Evaluate, RocAucCountsOrderedPairs) {
  // Closed forms: perfect ranking 1, reversed 0, all tied 0.5, one of two pairs right 0.5.
  EXPECT_DOUBLE_EQ(roc_auc({0.9, 0.8, 0.1}, {true, true, false}), 1.0);
  EXPECT_DOUBLE_EQ(roc_auc({0.1, 0.2, 0.9}, {true, true, false}), 0.0);
  EXPECT_DOUBLE_EQ(roc_auc({0.5, 0.5, 0.5}, {true, false, false}), 0.5);
  EXPECT_DOUBLE_EQ(roc_auc({0.5, 0.9, 0.1}, {true, false, false}), 0.5);
  EXPECT_TRUE(std::isnan(roc_auc({0.5, 0.6}, {false, false})));
  const ErrorSummary s = summarise(std::vector<double>{10, 30, 60, 20});
  EXPECT_DOUBLE_EQ(s.median_mm, 25.0);
  EXPECT_DOUBLE_EQ(s.max_mm, 60.0);
  EXPECT_DOUBLE_EQ(s.within_20mm, 0.5);
  EXPECT_DOUBLE_EQ(s.within_50mm, 0.75);
}

TEST(Fusion, TakesTheMedoidPerMarker) {
  Eigen::MatrixX3d V(4, 3);
  V << 0, 0, 0, 0.001, 0, 0, 0.5, 0, 0, 0, 0.2, 0;
  const auto frame = [](int a, int b, double conf) {
    Registration r;
    PlacedMarker m;
    m.name = "A", m.vertex = a, m.confidence = conf;
    r.markers.push_back(m);
    m.name = "B", m.vertex = b, m.confidence = conf;
    r.markers.push_back(m);
    return r;
  };
  Registration only_a = frame(0, 3, 1.0);
  only_a.markers.pop_back();
  only_a.missing = {"B", "C"};
  // A at vertices 0, 1, 2, 0: the medoid is 0 (the least summed distance); B at 3 three times.
  const Registration f =
      fuse_registrations({frame(0, 3, 1.0), frame(1, 3, 0.5), frame(2, 3, 1.0), only_a}, V, 0.01);
  ASSERT_EQ(f.markers.size(), 2u);
  const PlacedMarker* a = f.find("A");
  const PlacedMarker* b = f.find("B");
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->vertex, 0);
  EXPECT_EQ(a->frames, 4);
  EXPECT_DOUBLE_EQ(a->spread, 0.001);  // distances 0, 0.001, 0.5, 0: the median (upper) is 0.001
  EXPECT_DOUBLE_EQ(a->confidence, (3.5 / 4.0) * (3.0 / 4.0));  // mean confidence x share close
  EXPECT_EQ(b->vertex, 3);
  EXPECT_DOUBLE_EQ(b->spread, 0.0);
  EXPECT_EQ(b->frames, 3);
  EXPECT_EQ(f.missing, (std::vector<std::string>{"C"}));
  EXPECT_THROW(fuse_registrations({}, V, 0.01), pgm::Error);
}
