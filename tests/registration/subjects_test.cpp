// The evaluation on subjects the project did not make (subjects.hpp) and the body-fit method on
// it: MakeHuman's base.obj, its rig and targets, and the CMU trials from ../shared/data.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <filesystem>

#include "base_body.hpp"
#include "pgm/error.hpp"
#include "registration/evaluate.hpp"
#include "registration/markers.hpp"
#include "registration/mesh.hpp"
#include "registration/mesh_priors.hpp"
#include "registration/subjects.hpp"
#include "test_support.hpp"

using namespace registration;

namespace {

constexpr const char* kRig = test_support::kMakeHumanRig;

const BaseBody& base() {
  return test_support::base_body();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

Eigen::Vector3d at(const std::string& marker) {
  return base().mesh.V.row(base().landmark_vertices().at(marker));
}

// For the body fit's tests on the mesh's own shape posed by its rig: a turn about x in degrees,
// the body fit from the 11 rough priors, a frame with every marker, a marker's error (metres).
Eigen::Vector3d turn_x(double deg) {
  return Eigen::Vector3d(deg * M_PI / 180.0, 0.0, 0.0);
}
const Registrar& body_fit() {
  static const Registrar reg(base().mesh, base().body, MarkerSet::cmu41(),
                             rough_priors(base(), suite_prior_markers(), 3), [] {
                               RegistrationOptions o;
                               o.method = Method::BodyFit;
                               return o;
                             }());
  return reg;
}
SubjectFrame own_shape_frame(const BodyPose& pose, unsigned seed) {
  MarkerPlacement placement;
  placement.max_missing = 0;
  return place_markers(pose_body(base().mesh.V, base().rig, pose), base().body_faces,
                       base().landmarks, placement, seed);
}
double error_of(const PlacedMarker& m, const SubjectFrame& f) {
  return (base().mesh.V.row(m.vertex) - base().mesh.V.row(f.truth.at(m.name))).norm();
}

}  // namespace

TEST(Subjects, LandmarksSitWhereTheMarkerGuideSays) {
  SKIP_WITHOUT_DATA(kRig);
  const auto& landmarks = base().landmarks;
  ASSERT_EQ(landmarks.size(), 41u);
  const auto body = base().body;
  for (const Landmark& l : landmarks) {
    EXPECT_TRUE(std::binary_search(body.begin(), body.end(), l.vertex)) << l.marker;
    EXPECT_FALSE(l.anatomy.empty()) << l.marker;
    // The subject's left is +X on base.obj.
    if (l.marker[0] == 'L') {
      EXPECT_GT(base().mesh.V(l.vertex, 0), 0.0) << l.marker;
    } else if (l.marker[0] == 'R') {
      EXPECT_LT(base().mesh.V(l.vertex, 0), 0.0) << l.marker;
    }
  }
  // Up the body (Y): feet, knee, waist, sternum, clavicle, head.
  EXPECT_LT(at("LHEE").y(), at("LANK").y());
  EXPECT_LT(at("LANK").y(), at("LKNE").y());
  EXPECT_LT(at("LKNE").y(), at("LFWT").y());
  EXPECT_LT(at("LFWT").y(), at("STRN").y());
  EXPECT_LT(at("STRN").y(), at("CLAV").y());
  EXPECT_LT(at("CLAV").y(), at("C7").y() + 0.05);
  EXPECT_LT(at("C7").y(), at("LFHD").y());
  // Front (+Z) and back.
  for (const char* front : {"CLAV", "STRN", "LFWT", "RFWT", "LFHD", "LTOE"})
    EXPECT_GT(at(front).z(), 0.02) << front;
  for (const char* back : {"C7", "T10", "RBAC", "LBWT", "RBWT", "LBHD", "LHEE"})
    EXPECT_LT(at(back).z(), 0.0) << back;
  // The shin markers on the shank's lateral side, as in CMU's trials: within 3 cm of the line
  // from the lateral knee to the lateral ankle, and out to the side of it more than forwards or
  // backwards.
  for (const char* side : {"L", "R"}) {
    const Eigen::Vector3d knee = at(std::string(side) + "KNE"),
                          ankle = at(std::string(side) + "ANK");
    const Eigen::Vector3d shin = at(std::string(side) + "SHN"), axis = (knee - ankle).normalized();
    const Eigen::Vector3d off = (shin - ankle) - (shin - ankle).dot(axis) * axis;
    EXPECT_LT(off.norm(), 0.03) << side;
    EXPECT_GT(std::abs(off.x()), std::abs(off.z())) << side;
  }
  // The elbow and wrist down the arm, the thumb side of the wrist in front of the other.
  EXPECT_GT(at("LSHO").y(), at("LELB").y());
  EXPECT_GT(at("LELB").y(), at("LWRB").y());
  EXPECT_GT(at("LWRA").z(), at("LWRB").z());
}

// The landmarks are where CMU's subjects wore the markers: on parts that do not bend, the
// distances between landmarks (11 mm off the skin, as markers sit) match the shared trials'
// median distances between the same markers in frame 0. Before the head band, waist, sternum
// and T10 rules were re-read off these trials, the front head markers were 62 mm apart where
// the trials' are 160 mm, and the back ones 200 mm below C7 where the trials' are 140 mm.
TEST(Subjects, LandmarksMatchTheRealTrialsMarkerGeometry) {
  SKIP_WITHOUT_DATA(kRig);
  SKIP_WITHOUT_DATA("mocap/07_01.c3d");
  std::vector<MarkerFrame> frames;
  for (const auto& e : std::filesystem::directory_iterator(test_support::data_file("mocap")))
    if (e.path().extension() == ".c3d") frames.push_back(read_c3d(e.path()).frame(0));
  const Eigen::MatrixX3d N = vertex_normals(base().body_faces);
  const auto marker_at = [&](const std::string& m) -> Eigen::Vector3d {
    const int v = base().landmark_vertices().at(m);
    return base().mesh.V.row(v).transpose() + 0.011 * N.row(v).transpose();
  };
  const std::vector<std::pair<const char*, const char*>> rigid = {
      {"LFHD", "RFHD"}, {"LBHD", "RBHD"}, {"LFHD", "LBHD"}, {"RFHD", "RBHD"}, {"LFHD", "RBHD"},
      {"C7", "LBHD"},   {"C7", "LFHD"},   {"C7", "CLAV"},   {"CLAV", "STRN"}, {"C7", "T10"},
      {"LFWT", "RFWT"}, {"LBWT", "RBWT"}, {"LFWT", "LBWT"}, {"RFWT", "RBWT"}};
  for (const auto& [a, b] : rigid) {
    std::vector<double> real;
    for (const MarkerFrame& f : frames) {
      const int i = f.find(a), j = f.find(b);
      if (i >= 0 && j >= 0 && f.valid[std::size_t(i)] && f.valid[std::size_t(j)])
        real.push_back((f.positions.col(i) - f.positions.col(j)).norm());
    }
    ASSERT_GE(real.size(), 4u) << a << "-" << b;
    // The trials' subjects are 0.99-1.11 times base.obj's height (heel to head band), and their
    // distances spread by about 10% round the median: 15% is the room that leaves.
    const double landmark = (marker_at(a) - marker_at(b)).norm();
    EXPECT_NEAR(landmark / median(real), 1.0, 0.15)
        << a << "-" << b << ": landmarks " << 1000 * landmark << " mm, trials "
        << 1000 * median(real) << " mm";
  }
}

TEST(Subjects, ShapesAndPosesMoveTheBodyAsAsked) {
  SKIP_WITHOUT_DATA(kRig);
  const BaseBody& b = base();
  EXPECT_TRUE(pose_body(b.mesh.V, b.rig, {}).isApprox(b.mesh.V, 1e-12));
  const auto height = [&](const Eigen::MatrixX3d& V) {
    double lo = INFINITY, hi = -INFINITY;
    for (int v : b.body) lo = std::min(lo, V(v, 1)), hi = std::max(hi, V(v, 1));
    return hi - lo;
  };
  const double h0 = height(b.mesh.V);
  const ShapeTarget& tall = b.targets.at("male-young-averagemuscle-averageweight-maxheight");
  EXPECT_GT(height(apply_targets(b.mesh.V, {{&tall, 0.3}})), 1.05 * h0);
  // Every pose bends the body; the halves share no subject.
  for (Half half : {Half::Development, Half::Test})
    for (const PoseSpec& p : poses(half)) {
      const Eigen::MatrixX3d V = pose_body(b.mesh.V, b.rig, p.pose);
      if (!p.pose.empty()) {
        EXPECT_GT((V - b.mesh.V).rowwise().norm().maxCoeff(), 0.05) << p.name;
      }
    }
  for (const SubjectSpec& dev : subjects(Half::Development))
    for (const SubjectSpec& test : subjects(Half::Test)) EXPECT_NE(dev.targets, test.targets);
}

TEST(Subjects, MarkersGoOffTheSkinInAZUpLab) {
  SKIP_WITHOUT_DATA(kRig);
  const BaseBody& b = base();
  MarkerPlacement placement;
  placement.noise = 0.0;
  placement.max_missing = 0;
  const SubjectFrame f = place_markers(b.mesh.V, b.body_faces, b.landmarks, placement, 3);
  ASSERT_EQ(f.frame.names.size(), 41u);
  EXPECT_EQ(f.truth, b.landmark_vertices());
  // Heads high along the lab's Z; pairwise distances are the body's, give or take the offsets.
  const auto z = [&](const std::string& m) { return f.frame.positions.col(f.frame.find(m)); };
  EXPECT_GT(z("LFHD").z() - z("LHEE").z(), 1.4);
  const double d_body = (at("LKNE") - at("RKNE")).norm(), d_lab = (z("LKNE") - z("RKNE")).norm();
  EXPECT_NEAR(d_lab, d_body, 2 * placement.offset_max);
  // The same seed gives the same frame; missing markers are NaN and flagged.
  placement.max_missing = 2;
  const SubjectFrame a = place_markers(b.mesh.V, b.body_faces, b.landmarks, placement, 5);
  const SubjectFrame again = place_markers(b.mesh.V, b.body_faces, b.landmarks, placement, 5);
  EXPECT_EQ(a.frame.names, again.frame.names);
  for (std::size_t c = 0; c < a.frame.names.size(); ++c)
    if (!a.frame.valid[c]) {
      EXPECT_TRUE(a.frame.positions.col(Eigen::Index(c)).hasNaN());
    }
}

TEST(Subjects, RoughPriorsAreTenToThirtyMillimetresOff) {
  SKIP_WITHOUT_DATA(kRig);
  const auto priors = rough_priors(base(), suite_prior_markers(), 7);
  ASSERT_EQ(priors.size(), suite_prior_markers().size());
  for (const auto& [name, v] : priors) {
    const double d = (base().mesh.V.row(v).transpose() - at(name)).norm();
    EXPECT_GE(d, 0.010) << name;
    EXPECT_LE(d, 0.030) << name;
  }
}

TEST(Subjects, TruthPriorsAreEveryLandmark) {
  SKIP_WITHOUT_DATA(kRig);
  const auto truth = suite_priors(base(), SuitePriors::Truth, 7);
  EXPECT_EQ(truth, base().landmark_vertices());
  EXPECT_EQ(truth.size(), 41u);
  EXPECT_EQ(suite_priors(base(), SuitePriors::Rough, 7),
            rough_priors(base(), suite_prior_markers(), 7));
  EXPECT_EQ(suite_priors(base(), SuitePriors::Proposed, 7).size(), suite_prior_markers().size());
  EXPECT_EQ(suite_priors(base(), SuitePriors::TruthStarts, 7), truth);
  EXPECT_EQ(suite_priors_from_string("truth-starts"), SuitePriors::TruthStarts);
  EXPECT_EQ(suite_priors_from_string("rough-atlas"), SuitePriors::RoughAtlas);
  // Rough places: the mesh's proposals for the other 30 markers, each 10-30 mm off.
  const auto places = rough_places(base(), 7);
  const auto proposed = propose_priors(base().mesh, base().body).priors;
  EXPECT_EQ(places.size(), 30u);
  for (const auto& [name, v] : places) {
    const double d = (base().mesh.V.row(v) - base().mesh.V.row(proposed.at(name))).norm();
    EXPECT_GE(d, 0.010) << name;
    EXPECT_LE(d, 0.030) << name;
  }
  EXPECT_THROW(suite_priors_from_string("exact"), pgm::Error);
}

namespace {

// The development half, frame by frame, by the body fit; and all shaped cases' errors pooled.
SuiteOptions dev_body_fit() {
  SuiteOptions o;
  o.half = Half::Development;
  o.registration.method = Method::BodyFit;
  o.trial_frames = 0;
  return o;
}
std::vector<double> shaped_errors(const SuiteReport& r) {
  std::vector<double> all;
  for (const CaseErrors& c : r.shaped)
    all.insert(all.end(), c.errors_mm.begin(), c.errors_mm.end());
  return all;
}

}  // namespace

// The figures the README reports come from `mocapreg suite`; these bounds hold them with a
// margin (the suite is deterministic; the margins allow for floating-point differences between
// compilers).
TEST(BodyFit, PlacesTheMeshsOwnRestPoseFromRoughPriors) {
  SKIP_WITHOUT_DATA(kRig);
  SuiteOptions o = dev_body_fit();
  const SuiteReport r = run_subject_suite(base(), o);
  EXPECT_EQ(r.own_rest.errors_mm.size(), 41u);
  EXPECT_LE(median(r.own_rest.errors_mm), 5.0);
  EXPECT_GE(summarise(r.own_rest.errors_mm).within_20mm, 0.8);

  const std::vector<double> body_fit = shaped_errors(r);
  o.registration.method = Method::Paper;
  const std::vector<double> paper = shaped_errors(run_subject_suite(base(), o));
  // On shaped, posed subjects the body fit is well ahead of the paper's method.
  EXPECT_LT(median(body_fit), 0.8 * median(paper));
  EXPECT_GT(summarise(body_fit).within_20mm, summarise(paper).within_20mm + 0.1);
}

// A deep crouch bends the thighs 90 degrees and more at the hip. The body fit once started a
// leg folded onto the waist (the development half's right feet 16-41 cm off) and split the hip
// bend between the thighs and a pelvis tilted with them; every marker below the knee now stays
// within 50 mm (the knees themselves are up to 95 mm off: MakeHuman's skinning bends the
// front-waist skin with the lumbar spine, and the hip centre from the waist markers lies 5-9 cm
// in front of the rig's hip, which the hip bend turns along the thigh).
TEST(BodyFit, ACrouchKeepsTheLowerLegsOnTheirLegs) {
  SKIP_WITHOUT_DATA(kRig);
  const auto pose_list = poses(Half::Development);
  const auto crouch = std::find_if(pose_list.begin(), pose_list.end(),
                                   [](const PoseSpec& p) { return p.name == "crouch"; });
  ASSERT_NE(crouch, pose_list.end());
  const auto subject_list = subjects(Half::Development);
  for (std::size_t s = 0; s < subject_list.size(); ++s) {
    MarkerPlacement placement;
    placement.seed = 1000u + unsigned(s);
    const SubjectFrame f =
        place_markers(pose_body(shaped_vertices(base(), subject_list[s]), base().rig, crouch->pose),
                      base().body_faces, base().landmarks, placement, 5);
    for (const PlacedMarker& m : body_fit().run(f.frame).markers) {
      if (std::string("SHN ANK HEE TOE MT5").find(m.name.substr(1)) == std::string::npos) continue;
      const double error =
          (base().mesh.V.row(m.vertex) - base().mesh.V.row(f.truth.at(m.name))).norm();
      EXPECT_LE(1000.0 * error, 50.0) << subject_list[s].name << " " << m.name;
    }
  }
}

// Truth and truth-starts give the fit the same exact starts; under truth every marker's true
// vertex also holds the fit, under truth-starts only the 11 suite markers do. Measured on the
// development half, frame by frame: 0.0 and 17.6 mm (rough priors and the mesh's places: 7.0):
// exact starts alone do not keep the fit on the answer, though its segments could hold it (the
// next test).
TEST(BodyFit, ExactStartsAloneDoNotKeepTheFitOnTheAnswer) {
  SKIP_WITHOUT_DATA(kRig);
  const auto shaped_median = [&](SuitePriors priors) {
    SuiteOptions o = dev_body_fit();
    o.priors = priors;
    return median(shaped_errors(run_subject_suite(base(), o)));
  };
  const double held = shaped_median(SuitePriors::Truth),
               started = shaped_median(SuitePriors::TruthStarts);
  EXPECT_LT(held, 10.0);
  EXPECT_GT(started, 1.5 * held);

  // A holding prior that is no marker of the set is refused.
  RegistrationOptions bad;
  bad.method = Method::BodyFit;
  bad.bodyfit.holding_priors = {"CLAV", "NOPE"};
  const Registrar reg(base().mesh, base().body, MarkerSet::cmu41(),
                      rough_priors(base(), suite_prior_markers(), 3), bad);
  const SubjectFrame f = place_markers(base().mesh.V, base().body_faces, base().landmarks, {}, 9);
  try {
    reg.run(f.frame);
    ADD_FAILURE() << "ran with an unknown holding prior";
  } catch (const pgm::Error& e) {
    EXPECT_NE(std::string(e.what()).find("\"NOPE\""), std::string::npos) << e.what();
  }
}

// The mesh's places for the 30 markers a person does not click hold the fit along the skin.
// Measured on the development half, frame by frame: 7.0 mm with them, 14.4 mm with each moved
// 10-30 mm (rough-atlas: a template whose rules miss), 23.2 mm without them.
TEST(BodyFit, TheMeshsPlacesForEveryMarkerHoldTheFit) {
  SKIP_WITHOUT_DATA(kRig);
  const auto shaped_median = [&](SuitePriors priors, bool places) {
    SuiteOptions o = dev_body_fit();
    o.priors = priors;
    o.registration.bodyfit.mesh_places = places;
    return median(shaped_errors(run_subject_suite(base(), o)));
  };
  const double with = shaped_median(SuitePriors::Rough, true),
               rough = shaped_median(SuitePriors::RoughAtlas, true),
               without = shaped_median(SuitePriors::Rough, false);
  EXPECT_LE(with, 10.0);
  EXPECT_LE(rough, 15.5);
  EXPECT_LT(rough, 0.8 * without);
}

// Can rigid segments with a scale carry a shaped subject's markers to their landmarks at all?
// Each segment of three markers or more mapped by the similarity that best takes its frame
// markers onto their true places (the landmark vertex 11 mm off the skin, as the fit models a
// marker), each marker then to the nearest such place: on the development half the median is
// 0 mm, 99% within 20 mm, the worst 28 mm (test half: 40 mm). The model can hold the answer;
// what the fit lacks is what pins it (skin distances fix one coordinate of a marker in three).
TEST(BodyFit, ASimilarityPerSegmentCanCarryEveryMarkerToItsLandmark) {
  SKIP_WITHOUT_DATA(kRig);
  const BaseBody& b = base();
  const MarkerSet& set = MarkerSet::cmu41();
  const CandidateSurface& surface = body_fit().surface();
  const Eigen::MatrixX3d places = surface.positions() + 0.011 * surface.normals();
  const auto place_of = [&](int vertex) -> Eigen::Vector3d {
    return places.row(surface.state_of(vertex)).transpose();
  };
  MarkerPlacement placement;
  placement.max_missing = 0;
  std::vector<double> errors;
  for (const SubjectSpec& s : subjects(Half::Development)) {
    const Eigen::MatrixX3d shaped = shaped_vertices(b, s);
    for (const PoseSpec& pose : poses(Half::Development)) {
      const SubjectFrame f = place_markers(pose_body(shaped, b.rig, pose.pose), b.body_faces,
                                           b.landmarks, placement, 5);
      std::map<std::string, std::pair<Eigen::Vector3d, int>> mapped;  // sum of maps, count
      for (const SegmentDef& segment : set.segments()) {
        if (segment.markers.size() < 3) continue;
        Eigen::Matrix3Xd z(3, segment.markers.size()), x(3, segment.markers.size());
        for (std::size_t i = 0; i < segment.markers.size(); ++i) {
          const std::string& name = set.marker(segment.markers[i]);
          z.col(Eigen::Index(i)) = f.frame.positions.col(f.frame.find(name));
          x.col(Eigen::Index(i)) = place_of(f.truth.at(name));
        }
        const Eigen::Matrix4d T = Eigen::umeyama(z, x, true);
        for (std::size_t i = 0; i < segment.markers.size(); ++i) {
          auto& m = mapped.try_emplace(set.marker(segment.markers[i]), Eigen::Vector3d::Zero(), 0)
                        .first->second;
          m.first += T.topLeftCorner<3, 3>() * z.col(Eigen::Index(i)) + T.topRightCorner<3, 1>();
          ++m.second;
        }
      }
      for (const auto& [name, m] : mapped) {
        Eigen::Index nearest = 0;
        (places.rowwise() - (m.first / m.second).transpose())
            .rowwise()
            .squaredNorm()
            .minCoeff(&nearest);
        errors.push_back(1000.0 * (b.mesh.V.row(surface.vertex_of(int(nearest))) -
                                   b.mesh.V.row(f.truth.at(name)))
                                      .norm());
      }
    }
  }
  EXPECT_EQ(errors.size(), 16u * 37u);  // all but the thighs' and upper arms' two-marker pairs
  EXPECT_LE(median(errors), 5.0);
  EXPECT_GE(summarise(errors).within_20mm, 0.95);
  EXPECT_LE(*std::max_element(errors.begin(), errors.end()), 50.0);
}

// The markers CMU's guide places only somewhere along a segment are judged, on a real trial, at
// the subject's own share of the way along the bone: on the mesh's own shape that is the rule's
// landmark; a thigh marker worn 8 cm further down moves its landmark 8 cm down the thigh.
TEST(Subjects, OwnShareLandmarksFollowWhereTheSubjectWearsAMarker) {
  SKIP_WITHOUT_DATA(kRig);
  const auto& V = base().mesh.V;
  const auto fixed = base().landmark_vertices();
  const auto apart = [&](int a, int b) { return (V.row(a) - V.row(b)).norm(); };
  SubjectFrame f = own_shape_frame({}, 7);
  auto own = own_share_landmarks(base(), f.frame);
  ASSERT_EQ(own.size(), fixed.size());
  // Within a vertex: the markers stand 8-14 mm off the skin, the template's 11.
  for (const auto& [name, v] : fixed) EXPECT_LE(apart(own.at(name), v), 0.025) << name;

  MarkerFrame moved = f.frame;
  const auto column = [&](const char* name) { return moved.positions.col(moved.find(name)); };
  const Eigen::Vector3d down = (column("LKNE") - column("LTHI")).normalized();
  column("LTHI") += 0.08 * down;
  own = own_share_landmarks(base(), moved);
  EXPECT_NEAR(apart(own.at("LTHI"), fixed.at("LTHI")), 0.08, 0.025);
  EXPECT_LT(V(own.at("LTHI"), 1), V(fixed.at("LTHI"), 1));  // lower on the template (+Y up)
  EXPECT_LE(apart(own.at("RTHI"), fixed.at("RTHI")), 0.025);

  // Without the knee marker the thigh and shin markers keep the rule's landmarks.
  moved.valid[std::size_t(moved.find("LKNE"))] = 0;
  own = own_share_landmarks(base(), moved);
  EXPECT_EQ(own.at("LTHI"), fixed.at("LTHI"));
  EXPECT_EQ(own.at("LSHN"), fixed.at("LSHN"));
}

// The own-share landmarks against the truth where it is known: the development half's shaped
// subjects, standing, walking and reaching (in a crouch the hip centre from the waist markers is
// 5-8 cm off). Measured: median 0, max 46 mm (dev-male's LSHN; its LTHI vertex sits at 52% of
// the way from the hip to the knee marker, base.obj's at 59%).
TEST(Subjects, OwnShareLandmarksAreNearTheTruthOnShapedSubjects) {
  SKIP_WITHOUT_DATA(kRig);
  const auto& V = base().mesh.V;
  std::vector<double> errors;
  const auto shapes = subjects(Half::Development);
  for (std::size_t s = 0; s < shapes.size(); ++s) {
    const Eigen::MatrixX3d shaped = shaped_vertices(base(), shapes[s]);
    MarkerPlacement placement;
    placement.seed = 5u + unsigned(s);
    const auto all_poses = poses(Half::Development);
    for (std::size_t p = 0; p < all_poses.size(); ++p) {
      if (all_poses[p].name == "crouch") continue;
      const SubjectFrame f =
          place_markers(pose_body(shaped, base().rig, all_poses[p].pose), base().body_faces,
                        base().landmarks, placement, unsigned(p + 1));
      const auto own = own_share_landmarks(base(), f.frame);
      for (const char* side : {"L", "R"})
        for (const char* marker : {"THI", "SHN", "UPA", "FRM"})
          if (const auto it = f.truth.find(std::string(side) + marker); it != f.truth.end())
            errors.push_back((V.row(own.at(it->first)) - V.row(it->second)).norm());
    }
  }
  ASSERT_GT(errors.size(), 80u);
  EXPECT_EQ(median(errors), 0.0);
  EXPECT_LE(*std::max_element(errors.begin(), errors.end()), 0.05);
}

// A real CMU subject is another person than base.obj and placed the markers by hand: the
// default method puts most markers near their landmarks, one vertex per marker over the trial,
// and what it trusts is right.
TEST(BodyFit, PlacesARealTrialNearItsLandmarks) {
  SKIP_WITHOUT_DATA(kRig);
  SKIP_WITHOUT_DATA("mocap/07_01.c3d");
  const auto dir = test_support::temp_dir("one-trial");
  std::filesystem::create_directory_symlink(test_support::data_file("mesh"), dir / "mesh");
  std::filesystem::create_directories(dir / "mocap");
  std::filesystem::create_symlink(test_support::data_file("mocap/07_01.c3d"),
                                  dir / "mocap/07_01.c3d");
  const auto trials = run_real_trials(base(), dir, SuiteOptions{});
  ASSERT_EQ(trials.size(), 1u);
  const RealTrialReport& t = trials[0];
  EXPECT_EQ(t.first.errors_mm.size(), 41u);
  // Measured: 98% within 50 mm of the landmark in the least-bent frame, median spread 0 mm over
  // ten frames (before the landmarks were re-read off CMU's trials: 85%; before the mesh's places
  // held every marker: 63% and 27 mm).
  EXPECT_GE(summarise(t.chosen.errors_mm).within_50mm, 0.9);
  // Against the subject's own shares for the markers worn somewhere along a segment: 100%.
  EXPECT_GE(summarise(t.chosen_own.errors_mm).within_50mm, 0.95);
  EXPECT_LE(median(t.spread_mm), 15.0);
  std::size_t trusted = 0, trusted_near = 0, some_confidence = 0;
  for (const CaseErrors* c : {&t.first, &t.chosen})
    for (std::size_t k = 0; k < c->errors_mm.size(); ++k) {
      some_confidence += c->confidence[k] > 0.01;
      if (c->confidence[k] >= kTrustedConfidence) {
        ++trusted;
        trusted_near += c->errors_mm[k] <= 50.0;
      }
    }
  EXPECT_GT(some_confidence, 0u);
  EXPECT_EQ(trusted_near, trusted);
}

// The mesh itself with its right arm raised forward, straight or bent at the elbow: the forearm
// starts lined up with the upper arm (the template's arm is straight) and the pose prior gives
// way to the bend. Measured, the arm's six markers: raised 100 degrees, 26-48 mm off (23-79 in
// the clang sanitizer build: the turn search's choices differ in the last bits); raised 60 and
// bent 90, 56-170 mm. Before (the best of a sphere of turns for the forearm, which put the hand
// on the wrong side of the elbow): 160-681 and 70-446 mm.
TEST(BodyFit, FollowsARaisedAndABentArm) {
  SKIP_WITHOUT_DATA(kRig);
  const std::pair<BodyPose, double> cases[] = {
      {{{"upperarm01.R", turn_x(-100)}, {"lowerarm01.R", turn_x(-15)}}, 0.10},
      {{{"upperarm01.R", turn_x(-60)}, {"lowerarm01.R", turn_x(-90)}}, 0.20}};
  for (const auto& [pose, bound] : cases) {
    const SubjectFrame f = own_shape_frame(pose, 5);
    std::size_t arm = 0;
    for (const PlacedMarker& m : body_fit().run(f.frame).markers)
      for (const char* name : {"RUPA", "RELB", "RFRM", "RWRA", "RWRB", "RFIN"})
        if (m.name == name) {
          ++arm;
          EXPECT_LE(error_of(m, f), bound) << m.name << " (bound " << bound << " m)";
        }
    EXPECT_EQ(arm, 6u);
  }
}

// The bent arm of the test above without its elbow marker (occluded, as in real trials): the
// forearm turns about the elbow that the marker set puts where the wrist reflects through FRM.
// Measured: the five markers 64-173 mm off (the bound leaves room for the sanitizer build's other
// choices); without that joint the forearm, free, put the four below the elbow 524-755 mm off.
TEST(BodyFit, FollowsABentArmWithoutItsElbowMarker) {
  SKIP_WITHOUT_DATA(kRig);
  SubjectFrame f =
      own_shape_frame({{"upperarm01.R", turn_x(-60)}, {"lowerarm01.R", turn_x(-90)}}, 5);
  const int elbow = f.frame.find("RELB");
  ASSERT_GE(elbow, 0);
  f.frame.valid[std::size_t(elbow)] = 0;
  f.frame.positions.col(elbow).setConstant(std::numeric_limits<double>::quiet_NaN());
  std::size_t arm = 0;
  for (const PlacedMarker& m : body_fit().run(f.frame).markers)
    for (const char* name : {"RUPA", "RFRM", "RWRA", "RWRB", "RFIN"})
      if (m.name == name) {
        ++arm;
        EXPECT_LE(error_of(m, f), 0.25) << m.name;
      }
  EXPECT_EQ(arm, 5u);
}

// A deep crouch of the mesh's own shape (hips 90, knees 110 degrees): each shank starts lined up
// with its thigh unless no turn fits the skin better. Measured, the feet's eight markers over
// three frames: 182 mm on average (the crouch is still hard); when the choice also weighed the
// pull to the paper's answers, which a crouch puts far off, shanks stayed unbent: 332 mm.
TEST(BodyFit, BendsTheShanksOfADeepCrouch) {
  SKIP_WITHOUT_DATA(kRig);
  const BodyPose pose{{"upperleg01.L", turn_x(-90)},
                      {"upperleg01.R", turn_x(-90)},
                      {"lowerleg01.L", turn_x(110)},
                      {"lowerleg01.R", turn_x(110)}};
  double sum = 0.0;
  int feet = 0;
  for (unsigned seed : {5u, 6u, 7u}) {
    const SubjectFrame f = own_shape_frame(pose, seed);
    for (const PlacedMarker& m : body_fit().run(f.frame).markers)
      for (const char* name : {"LANK", "LHEE", "LTOE", "LMT5", "RANK", "RHEE", "RTOE", "RMT5"})
        if (m.name == name) sum += error_of(m, f), ++feet;
  }
  ASSERT_EQ(feet, 24);
  EXPECT_LE(sum / feet, 0.25);
}

// Bad subjects: one three times the mesh's size is registered all the same (the scale comes from
// the priors), and one with most markers missing places what it can without trusting a wrong
// answer.
TEST(BodyFit, RefusesAGiantCopesWithATallSubjectAndFewMarkers) {
  SKIP_WITHOUT_DATA(kRig);
  const BaseBody& b = base();
  MarkerPlacement placement;
  placement.max_missing = 0;
  const SubjectFrame f = place_markers(b.mesh.V, b.body_faces, b.landmarks, placement, 9);
  const Registrar reg(b.mesh, b.body, MarkerSet::cmu41(),
                      rough_priors(b, suite_prior_markers(), 3));
  const auto errors = [&](const Registration& r) {
    std::vector<double> e;
    for (const PlacedMarker& m : r.markers)
      e.push_back(1000.0 * (b.mesh.V.row(m.vertex) - b.mesh.V.row(f.truth.at(m.name))).norm());
    return e;
  };
  // A subject three times the mesh's height is a wrong length unit, not a person: on a real
  // trial (07_01 on base.obj a third of its size) the fit trusted 11 markers, 34 of 41 on other
  // vertices than at the right size. Refused, with the unit named.
  MarkerFrame giant = f.frame;
  giant.positions *= 3.0;
  try {
    reg.run(giant);
    ADD_FAILURE() << "registered a subject 3 times the mesh's size";
  } catch (const pgm::Error& e) {
    EXPECT_NE(std::string(e.what()).find("times the mesh's size"), std::string::npos) << e.what();
  }
  // Taller by a half is a person: registered.
  MarkerFrame tall = f.frame;
  tall.positions *= 1.5;
  const Registration r = reg.run(tall);
  EXPECT_NEAR(r.scale, 1.0 / 1.5, 0.03);
  EXPECT_LE(median(errors(r)), 20.0);

  MarkerFrame few = f.frame;  // the priors' markers and six more
  for (std::size_t c = 0; c < few.names.size(); ++c) {
    const auto& p = suite_prior_markers();
    const bool keep = std::find(p.begin(), p.end(), few.names[c]) != p.end() ||
                      few.names[c].ends_with("ELB") || few.names[c].ends_with("ANK") ||
                      few.names[c].ends_with("WRA");
    if (!keep) few.valid[c] = 0;
  }
  const Registration s = reg.run(few);
  EXPECT_EQ(s.markers.size(), 17u);
  const std::vector<double> e = errors(s);
  for (std::size_t k = 0; k < e.size(); ++k)
    if (s.markers[k].confidence >= kTrustedConfidence) {
      EXPECT_LE(e[k], 30.0) << s.markers[k].name;
    }
}
