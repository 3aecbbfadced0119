// describe_file (`mocapreg info`): summaries of files written here with the project's writers,
// whose counts are known by construction, and of the shared real files against PROVENANCE.md.

#include "registration/file_info.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "pgm/error.hpp"
#include "registration/markers.hpp"
#include "registration/mesh.hpp"
#include "registration/skeleton.hpp"
#include "registration/synth.hpp"
#include "test_support.hpp"

using namespace registration;

namespace {

std::vector<std::string> words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

// The summary's lines whose blank-separated words include `word`.
std::vector<std::string> lines_with_word(const std::string& text, const std::string& word) {
  std::istringstream in(text);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) {
    const auto w = words(line);
    if (std::find(w.begin(), w.end(), word) != w.end()) out.push_back(line);
  }
  return out;
}

// The one line that has `word`; fails the test when there is not exactly one.
std::string line_with_word(const std::string& text, const std::string& word) {
  const auto found = lines_with_word(text, word);
  EXPECT_EQ(found.size(), 1u) << "lines with '" << word << "' in:\n" << text;
  return found.empty() ? std::string() : found.front();
}

// The line that starts (after blanks) with `key`, e.g. "frames:".
std::string field(const std::string& text, const std::string& key) {
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const auto w = words(line);
    if (!w.empty() && w[0] == key) return line;
  }
  ADD_FAILURE() << "no '" << key << "' line in:\n" << text;
  return {};
}

// The word after `key` on its line, as a number.
double field_number(const std::string& text, const std::string& key) {
  const auto w = words(field(text, key));
  return w.size() > 1 ? std::stod(w[1]) : -1.0;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The missing-sample count on a marker's table row: "  <index>  <label>  <count> [(x%)]".
long long missing_of(const std::string& text, const std::string& label) {
  const auto w = words(line_with_word(text, label));
  return w.size() >= 3 ? std::stoll(w[2]) : -1;
}

// The label of the table row whose marker name (after the last ':') is `name`.
std::string label_of(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const auto w = words(line);
    if (w.size() < 3) continue;
    const std::string& label = w[1];
    if (label == name ||
        (label.size() > name.size() &&
         label.compare(label.size() - name.size() - 1, std::string::npos, ":" + name) == 0))
      return label;
  }
  return {};
}

// A small generated body: quick (1000 vertices, the least make_body makes) and deterministic.
const synth::SyntheticBody& body() {
  static const synth::SyntheticBody b = synth::make_body({1.75, 1000});
  return b;
}

class FileInfo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test_support::temp_dir(std::string("file-info-") +
                                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

// Five frames of the 41 CMU markers; marker m is missing in the first m % 4 frames, LTOE in all.
MarkerTrial generated_trial() {
  const std::vector<MotionFrame> frames = synth::walk_cycle(body(), 5);
  MarkerTrial trial = synth::make_trial(body(), frames);
  trial.first_frame = 17;
  for (std::size_t m = 0; m < trial.num_markers(); ++m)
    for (std::size_t f = 0; f < m % 4; ++f) trial.valid[f][m] = 0;
  const int ltoe = trial.find("LTOE");
  for (auto& v : trial.valid) v[static_cast<std::size_t>(ltoe)] = 0;
  return trial;
}

std::size_t expected_missing(const MarkerTrial& trial, std::size_t m) {
  std::size_t n = 0;
  for (const auto& v : trial.valid) n += v[m] == 0;
  return n;
}

}  // namespace

TEST_F(FileInfo, C3DCountsRateUnitsLabelsAndMissingSamples) {
  const MarkerTrial trial = generated_trial();
  const auto path = dir_ / "trial.c3d";
  write_c3d(path, trial, {C3DStorage::Integer, C3DProcessor::DEC, "cm"});
  const std::string info = describe_file(path);

  EXPECT_TRUE(contains(info, path.string() + ": C3D")) << info;
  EXPECT_EQ(field_number(info, "frames:"), 5);
  EXPECT_TRUE(contains(field(info, "frames:"), "numbered 17 to 21")) << info;
  EXPECT_EQ(field_number(info, "rate:"), 120);
  EXPECT_EQ(words(field(info, "units:"))[1], "cm");
  EXPECT_EQ(field_number(info, "markers:"), 41);
  EXPECT_TRUE(contains(info, "CMU 41-marker set: all present")) << info;
  ASSERT_EQ(trial.labels.size(), 41u);
  for (std::size_t m = 0; m < trial.num_markers(); ++m)
    EXPECT_EQ(missing_of(info, trial.labels[m]), static_cast<long long>(expected_missing(trial, m)))
        << trial.labels[m];
  EXPECT_EQ(missing_of(info, "synth:LTOE"), 5);
}

TEST_F(FileInfo, C3DNamesTheAbsentCmuMarkers) {
  MarkerTrial trial = generated_trial();
  // Drop RFHD and RMT5 (columns 1 and 40), keep the rest in order.
  const std::vector<std::string> gone = {"RFHD", "RMT5"};
  MarkerTrial kept = trial;
  kept.labels.clear();
  kept.names.clear();
  std::vector<Eigen::Index> columns;
  for (std::size_t m = 0; m < trial.num_markers(); ++m) {
    if (std::find(gone.begin(), gone.end(), trial.names[m]) != gone.end()) continue;
    columns.push_back(static_cast<Eigen::Index>(m));
    kept.labels.push_back(trial.labels[m]);
    kept.names.push_back(trial.names[m]);
  }
  for (std::size_t f = 0; f < trial.num_frames(); ++f) {
    kept.frames[f] = trial.frames[f](Eigen::all, columns);
    kept.valid[f].clear();
    for (Eigen::Index c : columns)
      kept.valid[f].push_back(trial.valid[f][static_cast<std::size_t>(c)]);
  }
  // Upper-case extension: chosen by extension in any case.
  const auto path = dir_ / "TRIAL.C3D";
  write_c3d(path, kept);
  const std::string info = describe_file(path);
  EXPECT_EQ(field_number(info, "markers:"), 39);
  EXPECT_TRUE(contains(info, "39 of 41 present; absent: RFHD RMT5")) << info;
  EXPECT_TRUE(lines_with_word(info, "synth:RFHD").empty());
}

TEST_F(FileInfo, TrcAndCsvMarkerFiles) {
  const auto trc = dir_ / "t.trc";
  std::ofstream(trc) << "PathFileType\t4\t(X/Y/Z)\tt.trc\n"
                        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n"
                        "60\t60\t3\t2\tmm\n"
                        "Frame#\tTime\tLFHD\t\t\tCLAV\n"
                        "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
                        "5\t0\t1\t2\t3\t4\t5\t6\n"
                        "6\t0.0167\t\t\t\t4\t5\t6\n"
                        "7\t0.0333\t\t\t\t\t\t\n";
  const std::string info = describe_file(trc);
  EXPECT_TRUE(contains(info, ": TRC")) << info;
  EXPECT_EQ(field_number(info, "frames:"), 3);
  EXPECT_TRUE(contains(field(info, "frames:"), "numbered 5 to 7")) << info;
  EXPECT_EQ(field_number(info, "rate:"), 60);
  EXPECT_EQ(field_number(info, "markers:"), 2);
  EXPECT_EQ(missing_of(info, "LFHD"), 2);
  EXPECT_EQ(missing_of(info, "CLAV"), 1);
  EXPECT_TRUE(contains(info, "2 of 41 present")) << info;

  const auto csv = dir_ / "m.Csv";
  std::ofstream(csv) << "# units: m\nframe,LFHD_x,LFHD_y,LFHD_z\n1,1,2,3\n2,,,\n";
  const std::string csv_info = describe_file(csv);
  EXPECT_TRUE(contains(csv_info, ": CSV")) << csv_info;
  EXPECT_EQ(field_number(csv_info, "frames:"), 2);
  EXPECT_TRUE(contains(field(csv_info, "rate:"), "not given")) << csv_info;
  EXPECT_EQ(words(field(csv_info, "units:"))[1], "m");
  EXPECT_EQ(missing_of(csv_info, "LFHD"), 1);
}

TEST_F(FileInfo, AsfBonesUnitsAndRootOrder) {
  Skeleton skeleton = body().skeleton;
  skeleton.metres_per_unit = 0.0254 / 0.45;  // CMU's `length 0.45`
  const auto path = dir_ / "s.asf";
  write_asf(path, skeleton);
  const std::string info = describe_file(path);
  std::size_t dofs = skeleton.root_order.size();
  for (std::size_t b = 1; b < skeleton.bones.size(); ++b) dofs += skeleton.bones[b].dofs.size();
  EXPECT_TRUE(contains(info, "ASF skeleton")) << info;
  EXPECT_EQ(field_number(info, "bones:"), static_cast<double>(skeleton.bones.size()));
  EXPECT_TRUE(contains(field(info, "bones:"), std::to_string(dofs) + " dofs")) << info;
  EXPECT_TRUE(contains(field(info, "units:"), "ASF length 0.45")) << info;
  EXPECT_NEAR(field_number(info, "units:"), 0.0254 / 0.45, 1e-6);  // 6 digits printed
  std::vector<std::string> order = words(field(info, "root"));
  order.erase(order.begin(), order.begin() + 2);  // "root order:"
  EXPECT_EQ(order, (std::vector<std::string>{"tx", "ty", "tz", "rx", "ry", "rz"}));
  // Each bone's row: name, parent, length, dofs.
  for (std::size_t b = 1; b < skeleton.bones.size(); ++b) {
    const Bone& bone = skeleton.bones[b];
    const auto rows = lines_with_word(info, bone.name);
    const auto row = std::find_if(rows.begin(), rows.end(),
                                  [&](const std::string& r) { return words(r)[0] == bone.name; });
    ASSERT_NE(row, rows.end()) << bone.name << " in\n" << info;
    const auto w = words(*row);
    ASSERT_GE(w.size(), 4u);
    EXPECT_EQ(w[1], skeleton.bones[static_cast<std::size_t>(bone.parent)].name);
    EXPECT_NEAR(std::stod(w[2]), bone.length, 0.5e-4) << bone.name;  // printed to 0.1 mm
    EXPECT_EQ(w.size() - 3, std::max<std::size_t>(bone.dofs.size(), 1)) << *row;
  }
}

TEST_F(FileInfo, AmcFramesAndBonesNeedTheSkeleton) {
  const Skeleton& skeleton = body().skeleton;
  Motion motion;
  motion.frames = synth::walk_cycle(body(), 7);
  write_asf(dir_ / "s.asf", skeleton);
  write_amc(dir_ / "m.amc", skeleton, motion);

  const std::string info = describe_file(dir_ / "m.amc", dir_ / "s.asf");
  EXPECT_TRUE(contains(info, "AMC motion")) << info;
  EXPECT_EQ(field_number(info, "frames:"), 7);
  std::size_t with_dofs = 0, values = 0;
  for (std::size_t b = 0; b < skeleton.bones.size(); ++b) {
    const std::size_t n = b == 0 ? skeleton.root_order.size() : skeleton.bones[b].dofs.size();
    with_dofs += n > 0;
    values += n;
  }
  const std::string bones = field(info, "bones:");
  EXPECT_EQ(field_number(info, "bones:"), static_cast<double>(skeleton.bones.size()));
  EXPECT_TRUE(contains(bones, std::to_string(with_dofs) + " with dofs")) << bones;
  EXPECT_TRUE(contains(bones, std::to_string(values) + " values per frame")) << bones;

  const std::string alone = describe_file(dir_ / "m.amc");
  EXPECT_TRUE(contains(alone, "needs its skeleton")) << alone;
  EXPECT_TRUE(contains(alone, "ASF")) << alone;
  EXPECT_THROW(describe_file(dir_ / "absent.amc"), pgm::ParseError);
  // The ASF goes with an AMC only.
  EXPECT_THROW(describe_file(dir_ / "s.asf", dir_ / "s.asf"), pgm::Error);
}

TEST_F(FileInfo, ObjVerticesFacesUnitHeightBoxAndGroups) {
  TriMesh mesh = body().mesh;
  // Three groups by the height of each face's first vertex: counts known here.
  mesh.group_names = {"feet", "middle", "top"};
  mesh.group_of_face.clear();
  std::vector<long long> count(3, 0);
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    const double y = mesh.V(mesh.F(f, 0), 1);
    const int g = y < 0.3 ? 0 : y < 1.2 ? 1 : 2;
    mesh.group_of_face.push_back(g);
    ++count[static_cast<std::size_t>(g)];
  }
  const auto path = dir_ / "body.obj";
  write_obj(path, mesh, LengthUnit::Centimetre);
  const std::string info = describe_file(path);

  EXPECT_TRUE(contains(info, "mesh (OBJ)")) << info;
  EXPECT_EQ(field_number(info, "vertices:"), static_cast<double>(mesh.num_vertices()));
  EXPECT_EQ(field_number(info, "faces:"), static_cast<double>(mesh.num_faces()));
  EXPECT_EQ(words(field(info, "file"))[2], "cm");
  // Six significant digits are printed; write_obj keeps more than that.
  EXPECT_NEAR(field_number(info, "height:"), mesh_height(mesh), 1e-5 * mesh_height(mesh));
  EXPECT_NEAR(field_number(info, "height:"), 1.75, 0.02);  // the body asked for
  const auto box = words(field(info, "bounding"));         // bounding box (m): x A to B, y ...
  ASSERT_EQ(box.size(), 15u) << field(info, "bounding");
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(std::stod(box[4 + 4 * k]), mesh.V.col(k).minCoeff(), 1e-5) << k;
    EXPECT_NEAR(std::stod(box[6 + 4 * k]), mesh.V.col(k).maxCoeff(), 1e-5) << k;
  }
  EXPECT_EQ(field_number(info, "groups:"), 3);
  for (std::size_t g = 0; g < 3; ++g) {
    const auto w = words(line_with_word(info, mesh.group_names[g]));
    ASSERT_EQ(w.size(), 2u);
    EXPECT_EQ(std::stoll(w[1]), count[g]) << mesh.group_names[g];
  }
}

TEST_F(FileInfo, PlyAndAMeshOfNoBodySize) {
  const auto ply = dir_ / "body.PLY";
  write_ply(ply, body().mesh, {}, LengthUnit::Millimetre);
  const std::string info = describe_file(ply);
  EXPECT_TRUE(contains(info, "mesh (PLY)")) << info;
  EXPECT_EQ(field_number(info, "vertices:"), static_cast<double>(body().mesh.num_vertices()));
  EXPECT_EQ(field_number(info, "faces:"), static_cast<double>(body().mesh.num_faces()));
  EXPECT_EQ(words(field(info, "file"))[2], "mm");
  EXPECT_TRUE(contains(info, "groups:    none")) << info;

  // A 5 cm tetrahedron written in metres: no unit makes it a person, and info says so instead
  // of failing as read_mesh's Auto does.
  TriMesh tiny;
  tiny.V.resize(4, 3);
  tiny.V << 0, 0, 0, 0.05, 0, 0, 0, 0.05, 0, 0, 0, 0.05;
  tiny.F.resize(4, 3);
  tiny.F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  write_obj(dir_ / "tiny.obj", tiny);
  const std::string small = describe_file(dir_ / "tiny.obj");
  EXPECT_TRUE(contains(field(small, "file"), "unknown")) << small;
  EXPECT_NEAR(field_number(small, "height:"), 0.05, 1e-9);
  EXPECT_TRUE(contains(field(small, "height:"), "file units")) << small;
  EXPECT_EQ(field_number(small, "faces:"), 4);
}

TEST_F(FileInfo, ReadersErrorsPropagate) {
  write_c3d(dir_ / "t.c3d", generated_trial());
  std::ifstream in(dir_ / "t.c3d", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(dir_ / "cut.c3d", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  try {
    describe_file(dir_ / "cut.c3d");
    ADD_FAILURE() << "a truncated C3D was described";
  } catch (const pgm::ParseError& e) {
    EXPECT_EQ(e.file(), (dir_ / "cut.c3d").string());
  }
  EXPECT_THROW(describe_file(dir_ / "absent.asf"), pgm::ParseError);
  EXPECT_THROW(describe_file(dir_ / "absent.obj"), pgm::ParseError);
  std::ofstream(dir_ / "notes.txt") << "not a mesh\n";
  EXPECT_THROW(describe_file(dir_ / "notes.txt"), pgm::Error);
}

// ---------------------------------------------------------------------------------------------
// The shared real files, against PROVENANCE.md.

TEST(FileInfoShared, Trial02_05) {
  SKIP_WITHOUT_DATA("mocap/02_05.c3d");
  const std::string info = describe_file(test_support::data_file("mocap/02_05.c3d"));
  EXPECT_EQ(field_number(info, "frames:"), 1854);
  EXPECT_EQ(field_number(info, "rate:"), 120);
  EXPECT_EQ(words(field(info, "units:"))[1], "mm");
  EXPECT_EQ(field_number(info, "markers:"), 41);
  EXPECT_TRUE(contains(info, "CMU 41-marker set: all present")) << info;
  // "RSHN is missing in 3 frames", and it is the only marker with gaps.
  std::size_t rows_with_gaps = 0;
  for (const std::string& name : synth::cmu41_marker_names()) {
    const std::string label = label_of(info, name);
    ASSERT_FALSE(label.empty()) << name << " in\n" << info;
    const long long missing = missing_of(info, label);
    rows_with_gaps += missing > 0;
    if (name == "RSHN") {
      EXPECT_EQ(missing, 3);
    }
  }
  EXPECT_EQ(rows_with_gaps, 1u);
}

TEST(FileInfoShared, Trial07_12WithItsSpuriousPoint) {
  SKIP_WITHOUT_DATA("mocap/07_12.c3d");
  const std::string info = describe_file(test_support::data_file("mocap/07_12.c3d"));
  EXPECT_EQ(field_number(info, "frames:"), 263);
  EXPECT_TRUE(contains(field(info, "frames:"), "numbered 202 to 464")) << info;
  EXPECT_EQ(field_number(info, "markers:"), 42);
  EXPECT_TRUE(contains(info, "CMU 41-marker set: all present")) << info;
  EXPECT_EQ(missing_of(info, "liu:RWRB-1"), 257);
}

TEST(FileInfoShared, Skeleton35AndItsWalk) {
  SKIP_WITHOUT_DATA("mocap/35.asf");
  SKIP_WITHOUT_DATA("mocap/35_01.amc");
  const auto asf = test_support::data_file("mocap/35.asf");
  const std::string skeleton = describe_file(asf);
  EXPECT_EQ(field_number(skeleton, "bones:"), 31);
  EXPECT_TRUE(contains(field(skeleton, "units:"), "ASF length 0.45")) << skeleton;
  const std::string motion = describe_file(test_support::data_file("mocap/35_01.amc"), asf);
  EXPECT_EQ(field_number(motion, "frames:"), 358);
  // "29 bone lines per frame": the root and 28 bones; lhipjoint and rhipjoint have no dofs.
  EXPECT_TRUE(contains(field(motion, "bones:"), "29 with dofs")) << motion;
}

TEST(FileInfoShared, BaseMesh) {
  SKIP_WITHOUT_DATA("mesh/base.obj");
  const std::string info = describe_file(test_support::data_file("mesh/base.obj"));
  EXPECT_EQ(field_number(info, "vertices:"), 19158);
  EXPECT_EQ(field_number(info, "faces:"), 2 * 18486);  // all quads
  EXPECT_EQ(words(field(info, "file"))[2], "dm");
  EXPECT_NEAR(field_number(info, "height:"), 1.6946, 1e-3);  // all vertices, helpers included
  EXPECT_EQ(field_number(info, "groups:"), 139);
  const auto body_row = words(line_with_word(info, "body"));
  ASSERT_EQ(body_row.size(), 2u);
  EXPECT_EQ(body_row[1], "26756");  // 13378 quads
}
