#include "registration/marker_set.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "articulated/segment_fit.hpp"
#include "pgm/error.hpp"
#include "registration/body_geodesic.hpp"
#include "registration/synth.hpp"

using namespace registration;

namespace {

std::vector<std::string> names(const MarkerSet& set, const std::vector<int>& markers) {
  std::vector<std::string> out;
  for (int m : markers) out.push_back(set.marker(m));
  return out;
}

std::vector<std::string> waypoints(const std::string& a, const std::string& b) {
  const MarkerSet& s = MarkerSet::cmu41();
  return names(s, s.waypoints(s.find(a), s.find(b)));
}

}  // namespace

TEST(MarkerSet, Cmu41IsTheDesignTable) {
  const MarkerSet& s = MarkerSet::cmu41();
  EXPECT_EQ(s.name(), "CMU41");
  ASSERT_EQ(s.size(), 41u);
  // Exactly the 41 CMU markers the synthetic body knows.
  const auto& all = synth::cmu41_marker_names();
  EXPECT_EQ(std::set<std::string>(s.markers().begin(), s.markers().end()),
            std::set<std::string>(all.begin(), all.end()));
  ASSERT_EQ(s.parts().size(), 8u);
  EXPECT_EQ(s.part(s.root_part()).name, "pelvis");
  EXPECT_EQ(s.marker(s.root_marker()), "CLAV");
  const auto part = [&](const std::string& m) { return s.part(s.part_of(s.find(m))); };
  EXPECT_EQ(s.marker(part("RELB").connecting), "RSHO");
  EXPECT_EQ(s.marker(part("LANK").connecting), "LFWT");
  EXPECT_EQ(s.marker(part("LBHD").connecting), "C7");
  EXPECT_EQ(s.part(part("LBHD").parent).name, "back");
  // Every marker is in exactly one step, connecting markers in the first.
  std::set<int> stepped;
  for (const auto& step : s.steps())
    for (int m : step) EXPECT_TRUE(stepped.insert(m).second);
  EXPECT_EQ(stepped.size(), 41u);
  for (const BodyPartDef& p : s.parts())
    if (p.connecting >= 0) {
      EXPECT_NE(std::find(s.steps()[0].begin(), s.steps()[0].end(), p.connecting),
                s.steps()[0].end())
          << p.name;
    }
  EXPECT_EQ(s.limbs().size(), 4u);
}

TEST(MarkerSet, WaypointsFollowThePartTree) {
  // Paths worked out by hand from the part tree of registration/data/cmu41.json.
  EXPECT_TRUE(waypoints("RELB", "RFIN").empty());  // one part: a straight line
  using V = std::vector<std::string>;
  EXPECT_EQ(waypoints("LELB", "CLAV"), (V{"LSHO"}));
  EXPECT_EQ(waypoints("LELB", "RELB"), (V{"LSHO", "RSHO"}));
  EXPECT_EQ(waypoints("LELB", "C7"), (V{"LSHO", "STRN", "T10"}));
  EXPECT_EQ(waypoints("RKNE", "LFWT"), (V{"RFWT"}));
  EXPECT_EQ(waypoints("LFHD", "RTOE"), (V{"C7", "T10", "RFWT"}));
  EXPECT_EQ(waypoints("RTOE", "LFHD"), (V{"RFWT", "T10", "C7"}));
  EXPECT_EQ(waypoints("LBWT", "LKNE"), (V{"LFWT"}));
}

TEST(MarkerSet, BodyPathLengthIsTheSumOfSegments) {
  const MarkerSet& s = MarkerSet::cmu41();
  std::vector<Eigen::Vector3d> p(s.size());
  for (std::size_t m = 0; m < s.size(); ++m)
    p[m] = Eigen::Vector3d(double(m % 5), double(m % 7) * 0.5, double(m % 3) * 2.0);
  const auto at = [&](int m) { return p[std::size_t(m)]; };
  const auto all = [](int) { return true; };
  const int lelb = s.find("LELB"), c7 = s.find("C7"), lsho = s.find("LSHO"), strn = s.find("STRN"),
            t10 = s.find("T10");
  const BodyPath path = body_path(s, lelb, c7, all);
  EXPECT_EQ(path.via, (std::vector<int>{lsho, strn, t10}));
  const double expected = (at(lelb) - at(lsho)).norm() + (at(lsho) - at(strn)).norm() +
                          (at(strn) - at(t10)).norm() + (at(t10) - at(c7)).norm();
  EXPECT_NEAR(path_length(path, at), expected, 1e-12);
  // An endpoint that is its own waypoint is not repeated; an unusable waypoint is skipped.
  EXPECT_EQ(body_path(s, lsho, c7, all).via, (std::vector<int>{strn, t10}));
  const BodyPath skip = body_path(s, lelb, c7, [&](int m) { return m != strn; });
  EXPECT_EQ(skip.via, (std::vector<int>{lsho, t10}));
  // Symmetric.
  EXPECT_DOUBLE_EQ(path_length(body_path(s, c7, lelb, all), at), path_length(path, at));
}

TEST(MarkerSet, RejectsBrokenFiles) {
  const auto bad = [](const std::string& text) {
    EXPECT_THROW(MarkerSet::from_json(text, "test.json"), pgm::ParseError) << text;
  };
  bad("not json");
  bad("[]");
  bad(R"({"parts": []})");
  bad(R"({"parts": [{"name": "a", "markers": ["X"]}, {"name": "b", "markers": ["Y"]}]})");
  bad(R"({"parts": [{"name": "a", "markers": ["X", "X"]}]})");
  bad(R"({"parts": [{"name": "a", "markers": ["X"]},
                    {"name": "b", "parent": "c", "connecting": "Y", "markers": ["Y"]}]})");
  bad(R"({"parts": [{"name": "a", "markers": ["X"]},
                    {"name": "b", "parent": "a", "markers": ["Y"]}]})");
  bad(R"({"parts": [{"name": "a", "markers": ["X"]},
                    {"name": "b", "parent": "a", "connecting": "Q", "markers": ["Y"]}]})");
  bad(R"({"parts": [{"name": "a", "markers": ["X"]},
                    {"name": "b", "parent": "c", "connecting": "Y", "markers": ["Y"]},
                    {"name": "c", "parent": "b", "connecting": "Z", "markers": ["Z"]}]})");
  bad(R"({"parts": [{"name": "a", "markers": ["X"]}], "steps": [["X"], ["X"]]})");
  bad(R"({"parts": [{"name": "a", "markers": ["X"]}], "steps": [["Q"]]})");
  bad(R"({"parts": [{"name": "a", "markers": ["X"]}], "limbs": [["X", "X"]]})");
  // Segments: a parent listed later or unknown, a joint without a parent, an "along" that is
  // not two markers, a distance without a direction, a weight that is not positive, marker
  // weights not one number per marker or not summing to 1.
  const std::string xyz = R"("parts": [{"name": "a", "markers": ["X", "Y", "Z"]}])";
  bad("{" + xyz + R"(, "segments": [{"name": "s", "parent": "t", "markers": ["X", "Y"]},
                                     {"name": "t", "markers": ["Y", "Z"]}]})");
  bad("{" + xyz + R"(, "segments": [{"name": "s", "markers": ["X", "Y"],
                                      "joint": {"markers": ["Z"]}}]})");
  const std::string parent = R"({"name": "p", "markers": ["Y", "Z"]}, )";
  for (const char* joint :
       {R"({"markers": []})", R"({"markers": ["Z"], "along": ["X"]})",
        R"({"markers": ["Z"], "along": ["X", "X"]})", R"({"markers": ["Z"], "distance": 0.1})",
        R"({"markers": ["Z"], "weight": 0})", R"({"markers": ["Q"]})",
        R"({"markers": ["Y", "Z"], "weights": [2]})",
        R"({"markers": ["Y", "Z"], "weights": [2, "a"]})",
        R"({"markers": ["Y", "Z"], "weights": [2, -0.5]})"})
    bad("{" + xyz + R"(, "segments": [)" + parent +
        R"({"name": "s", "parent": "p", "markers": ["X", "Y"], "joint": )" + joint + "}]}");
  try {
    MarkerSet::from_json(R"({"parts": [{"name": "a", "markers": ["X"]}], "steps": [["Q"]]})",
                         "my_set.json");
  } catch (const pgm::ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("my_set.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("Q"), std::string::npos) << e.what();
  }
}

TEST(MarkerSet, UnsteppedMarkersJoinLast) {
  const MarkerSet s = MarkerSet::from_json(
      R"({"parts": [{"name": "a", "markers": ["X", "Y", "Z"]}], "steps": [["Y"]]})", "t");
  ASSERT_EQ(s.steps().size(), 2u);
  EXPECT_EQ(names(s, s.steps()[1]), (std::vector<std::string>{"X", "Z"}));
}

TEST(MarkerSet, SegmentsFormATreeWithJoints) {
  const MarkerSet& s = MarkerSet::cmu41();
  const auto seg = [&](const std::string& name) {
    for (const SegmentDef& d : s.segments())
      if (d.name == name) return d;
    ADD_FAILURE() << "no segment " << name;
    return SegmentDef{};
  };
  EXPECT_EQ(s.segments().front().name, "pelvis");
  EXPECT_EQ(s.segments().front().parent, -1);
  for (const SegmentDef& d : s.segments()) {
    EXPECT_FALSE(d.bone.empty()) << d.name;                   // every segment turns with a bone
    EXPECT_LT(d.parent, &d - s.segments().data()) << d.name;  // parents first (-1: none)
  }
  EXPECT_EQ(s.segments()[std::size_t(seg("left_forearm").parent)].name, "left_upper_arm");
  ASSERT_TRUE(seg("head").joint.has_value());
  EXPECT_EQ(names(s, seg("head").joint->markers), (std::vector<std::string>{"C7", "CLAV"}));
  const auto shoulder = seg("right_upper_arm").joint;
  ASSERT_TRUE(shoulder.has_value());
  EXPECT_EQ(s.marker(shoulder->from), "CLAV");
  EXPECT_EQ(s.marker(shoulder->to), "STRN");
  EXPECT_GT(shoulder->distance, 0.0);
  EXPECT_LT(shoulder->weight, 1.0);
  // The elbow from the forearm's markers, for a frame without the elbow marker: FRM is half-way
  // from the elbow to the wrist, so the elbow is the wrist reflected through it.
  const auto elbow = seg("left_forearm").joint;
  ASSERT_TRUE(elbow.has_value());
  EXPECT_EQ(names(s, elbow->markers), (std::vector<std::string>{"LFRM", "LWRA", "LWRB"}));
  EXPECT_EQ(elbow->marker_weights, (std::vector<double>{2.0, -0.5, -0.5}));
  const Eigen::Vector3d frm(0.3, 1.0, 0.0), wra(0.5, 1.05, 0.0), wrb(0.5, 0.95, 0.0);
  std::vector<const Eigen::Vector3d*> position(s.size(), nullptr);
  position[std::size_t(s.find("LFRM"))] = &frm;
  position[std::size_t(s.find("LWRA"))] = &wra;
  position[std::size_t(s.find("LWRB"))] = &wrb;
  const auto point = detail::joint_point(*elbow, position, 1.7);
  ASSERT_TRUE(point.has_value());
  EXPECT_LT((point->point - Eigen::Vector3d(0.1, 1.0, 0.0)).norm(), 1e-12);  // closed form
  EXPECT_DOUBLE_EQ(point->weight, 0.3);
}

TEST(MarkerSet, FineSetSplitsTheLimbsAtTheirJoints) {
  const MarkerSet fine = MarkerSet::read(std::filesystem::path(PGMREG_SOURCE_DIR) /
                                         "registration/data/cmu41_fine.json");
  const MarkerSet& coarse = MarkerSet::cmu41();
  EXPECT_EQ(std::set<std::string>(fine.markers().begin(), fine.markers().end()),
            std::set<std::string>(coarse.markers().begin(), coarse.markers().end()));
  EXPECT_EQ(fine.parts().size(), 16u);
  const auto part = [&](const std::string& m) { return fine.part(fine.part_of(fine.find(m))); };
  EXPECT_EQ(part("LWRB").name, "left_forearm");
  EXPECT_EQ(fine.marker(part("LWRB").connecting), "LELB");
  EXPECT_EQ(part("RTOE").bone, "rfoot");
  EXPECT_EQ(names(fine, fine.waypoints(fine.find("RTOE"), fine.find("RTHI"))),
            (std::vector<std::string>{"RANK", "RKNE"}));
}
