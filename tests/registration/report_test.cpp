// RESULT.json's new fields and the HTML report: what the page carries is read back from it.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pgm/error.hpp"
#include "registration/report.hpp"
#include "registration/result_io.hpp"

namespace registration {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// A tetrahedron 1 m on a side, enough for placements on its four vertices.
TriMesh tetrahedron() {
  TriMesh m;
  m.V.resize(4, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  m.F.resize(4, 3);
  m.F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  return m;
}

Registration two_markers(const TriMesh& mesh) {
  Registration r;
  r.method = Method::BodyFit;
  PlacedMarker a;
  a.name = "CLAV";
  a.vertex = 1;
  a.prior_vertex = 0;
  a.step = 1;
  a.position = mesh.V.row(1).transpose();
  a.confidence = 0.9;
  a.fitted = {1.01, 0.002, 0.0};
  PlacedMarker b;
  b.name = "</script><b>";  // a name that must not end the page's data element
  b.vertex = 3;
  b.step = 2;
  b.position = mesh.V.row(3).transpose();
  r.markers = {a, b};
  r.missing = {"LFIN"};
  return r;
}

fs::path temp(const std::string& name) {
  return fs::temp_directory_path() / ("pgmreg_report_test_" + name);
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ResultFile, KeepsStepsPriorsAndFittedPositionsInTheMeshUnits) {
  const TriMesh mesh = tetrahedron();
  RunInfo info;
  info.metres_per_unit = 0.001;  // the mesh file was in millimetres
  info.units = "mm";
  const fs::path path = temp("result.json");
  write_result(path, two_markers(mesh), info);
  const ResultFile back = read_result(path);
  EXPECT_EQ(back.vertex.at("CLAV"), 1);
  EXPECT_EQ(back.step.at("CLAV"), 1);
  EXPECT_EQ(back.step.at("</script><b>"), 2);
  EXPECT_EQ(back.prior_vertex.at("CLAV"), 0);
  EXPECT_EQ(back.method, "bodyfit");
  ASSERT_EQ(back.fitted.count("CLAV"), 1u);
  EXPECT_EQ(back.fitted.count("</script><b>"), 0u);  // no fit: no field
  // Written in millimetres, read back in metres (1e-9: decimal round trip of 1010 mm).
  EXPECT_NEAR((back.fitted.at("CLAV") - Eigen::Vector3d(1.01, 0.002, 0.0)).norm(), 0.0, 1e-9);
  EXPECT_NE(slurp(path).find("\"fitted_position\""), std::string::npos);
  fs::remove(path);
}

TEST(ResultFile, AMalformedFittedPositionIsAParseError) {
  const fs::path path = temp("bad_fitted.json");
  std::ofstream(path) << R"({"markers": [{"name": "C7", "vertex": 1, "fitted_position": [1, 2]}]})";
  EXPECT_THROW(read_result(path), pgm::ParseError);
  std::ofstream(path) << R"({"parameters": {"units": "furlong"}, "markers": []})";
  EXPECT_THROW(read_result(path), pgm::ParseError);
  fs::remove(path);
}

TEST(Report, CarriesTheMarkersTheirTruthAndTheMeshIntoThePage) {
  if (!report_available()) GTEST_SKIP() << "this build has no report page (needs web/node_modules)";
  const TriMesh mesh = tetrahedron();
  const std::map<std::string, int> truth{{"CLAV", 2}};
  const Report report = make_report(two_markers(mesh), "a test", &truth);
  const fs::path path = temp("page.html");
  write_report(path, mesh, report);
  const std::string page = slurp(path);
  EXPECT_EQ(page.find("@REPORT_DATA@"), std::string::npos);
  EXPECT_EQ(page.find("@REPORT_SCRIPT@"), std::string::npos);
  for (const char* link : {"src=\"http", "href=\"http", "src=\"//"})  // nothing to fetch
    EXPECT_EQ(page.find(link), std::string::npos) << link;
  const std::string open = "<script type=\"application/json\" id=\"report-data\">";
  const std::size_t from = page.find(open) + open.size(), to = page.find("</script>", from);
  ASSERT_NE(to, std::string::npos);
  const json data = json::parse(page.substr(from, to - from));  // "<\/" is "</" in JSON
  EXPECT_EQ(data["title"], "a test");
  EXPECT_EQ(data["method"], "bodyfit");
  EXPECT_EQ(data["mesh"]["positions"].size(), 12u);
  EXPECT_EQ(data["mesh"]["faces"].size(), 12u);
  EXPECT_EQ(data["missing"], json::array({"LFIN"}));
  ASSERT_EQ(data["markers"].size(), 2u);
  const json& clav = data["markers"][0];
  EXPECT_EQ(clav["vertex"], 1);
  EXPECT_EQ(clav["trusted"], true);
  EXPECT_EQ(clav["prior_position"], json::array({0.0, 0.0, 0.0}));
  EXPECT_EQ(clav["fitted"], json::array({1.01, 0.002, 0.0}));
  EXPECT_NEAR(clav["error_mm"].get<double>(), 1000.0 * std::sqrt(2.0), 1e-9);  // vertex 1 vs 2
  const json& other = data["markers"][1];
  EXPECT_EQ(other["name"], "</script><b>");
  EXPECT_TRUE(other["confidence"].is_null() && other["error_mm"].is_null());
  fs::remove(path);
}

TEST(Report, CarriesEachFramesOwnPlacementsForTheSlider) {
  if (!report_available()) GTEST_SKIP() << "this build has no report page (needs web/node_modules)";
  const TriMesh mesh = tetrahedron();
  Registration one = two_markers(mesh), other = two_markers(mesh);
  other.markers[0].vertex = 2;
  other.markers.pop_back();  // the second frame did not place the other marker
  Report report = make_report(one, "frames");
  add_frames(report, {one, other}, {6, 9});
  const fs::path path = temp("frames.html");
  write_report(path, mesh, report);
  const std::string page = slurp(path);
  const std::string open = "<script type=\"application/json\" id=\"report-data\">";
  const std::size_t from = page.find(open) + open.size(), to = page.find("</script>", from);
  const json frames = json::parse(page.substr(from, to - from))["frames"];
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0]["label"], "frame 6");
  EXPECT_EQ(frames[1]["label"], "frame 9");
  EXPECT_EQ(frames[1]["markers"]["CLAV"]["vertex"], 2);
  EXPECT_EQ(frames[1]["markers"]["CLAV"]["position"], json::array({0.0, 1.0, 0.0}));
  EXPECT_FALSE(frames[1]["markers"].contains("</script><b>"));
  EXPECT_TRUE(frames[0]["markers"]["</script><b>"]["fitted"].is_null());
  fs::remove(path);
}

TEST(ResultFile, KeepsEachFramesOwnPlacementsForALaterReport) {
  const TriMesh mesh = tetrahedron();
  Registration one = two_markers(mesh), other = two_markers(mesh);
  other.markers[0].vertex = 2;
  other.markers.pop_back();
  RunInfo info;
  info.frames = {6, 9};
  const fs::path path = temp("frames.json");
  write_result(path, one, info, {one, other});
  const ResultFile back = read_result(path);
  ASSERT_EQ(back.frames.size(), 2u);
  EXPECT_EQ(back.frames[1].frame, 9);
  EXPECT_EQ(back.frames[1].markers.vertex, (std::map<std::string, int>{{"CLAV", 2}}));
  EXPECT_EQ(back.frames[0].markers.confidence.at("CLAV"), 0.9);
  // One frame: no per-frame copy.
  write_result(path, one, info, {one});
  EXPECT_TRUE(read_result(path).frames.empty());
  // The report of the saved result has the slider's frames, as one made while registering.
  write_result(path, one, info, {one, other});
  const Report report = make_report(read_result(path), "saved");
  ASSERT_EQ(report.frames.size(), 2u);
  EXPECT_EQ(report.frames[0].label, "frame 6");
  EXPECT_EQ(report.frames[1].markers.size(), 1u);
  EXPECT_EQ(report.frames[1].markers[0].vertex, 2);
  std::ofstream(path) << R"({"markers": [], "per_frame": [{"frame": -1, "markers": []}]})";
  EXPECT_THROW(read_result(path), pgm::ParseError);
  std::ofstream(path)
      << R"({"markers": [], "per_frame": [{"frame": 3, "markers": [{"name": 1}]}]})";
  try {
    read_result(path);
    ADD_FAILURE() << "accepted a per_frame marker without a name";
  } catch (const pgm::ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("per_frame, frame 3"), std::string::npos) << e.what();
  }
  fs::remove(path);
}

TEST(Report, DrawsOnlyTheCandidateGroupsFaces) {
  if (!report_available()) GTEST_SKIP() << "this build has no report page (needs web/node_modules)";
  TriMesh mesh = tetrahedron();
  mesh.group_names = {"body", "clothes"};
  mesh.group_of_face = {0, 1, 1, 0};
  Report report = make_report(two_markers(mesh), "groups");
  report.mesh_groups = {"body"};
  const fs::path path = temp("groups.html");
  write_report(path, mesh, report);
  const std::string page = slurp(path);
  const std::string faces = "\"faces\":[";
  const std::size_t from = page.find(faces) + faces.size();
  EXPECT_EQ(page.substr(from, page.find(']', from) - from), "0,2,1,1,2,3");  // faces 0 and 3
  fs::remove(path);
}

TEST(Report, AVertexTheMeshLacksIsAnErrorAndNoPage) {
  const TriMesh mesh = tetrahedron();
  ResultFile result;
  result.vertex["C7"] = 4;
  const fs::path path = temp("bad.html");
  fs::remove(path);
  try {
    write_report(path, mesh, make_report(result, "bad"));
    if (report_available()) ADD_FAILURE() << "no error for vertex 4 of 4";
  } catch (const pgm::Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
    if (report_available()) {
      EXPECT_NE(what.find("vertex 4"), std::string::npos) << what;
    }
  }
  EXPECT_FALSE(fs::exists(path));
}

}  // namespace
}  // namespace registration
