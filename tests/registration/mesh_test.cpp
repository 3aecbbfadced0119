// Meshes: reading OBJ, PLY and assimp formats with the file's own vertex numbering, bad input,
// normals, groups, the nearest-vertex index and the writers.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "pgm/error.hpp"
#include "registration/mesh.hpp"
#include "test_support.hpp"

namespace {

using registration::LabelledPoint;
using registration::LengthUnit;
using registration::MeshReadOptions;
using registration::read_mesh;
using registration::TriMesh;
using registration::write_glb;

constexpr const char* kBaseMesh = "mesh/base.obj";

std::filesystem::path write_file(const std::filesystem::path& path, const std::string& bytes) {
  // A new file, not a truncated one: ext4 flushes a file rewritten in place on close, which made
  // the fuzz loops 40 times slower.
  std::filesystem::remove(path);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TriMesh read_in_metres(const std::filesystem::path& path) {
  return read_mesh(path, MeshReadOptions{LengthUnit::Metre});
}

Eigen::MatrixX3i faces(std::initializer_list<std::array<int, 3>> rows) {
  Eigen::MatrixX3i F(static_cast<Eigen::Index>(rows.size()), 3);
  Eigen::Index r = 0;
  for (const auto& row : rows) F.row(r++) << row[0], row[1], row[2];
  return F;
}

// The read must fail with a pgm::ParseError whose message names the file (and, when given,
// contains `detail`).
void expect_parse_error(const std::filesystem::path& path, const std::string& detail = "",
                        LengthUnit units = LengthUnit::Metre) {
  try {
    read_mesh(path, MeshReadOptions{units});
    ADD_FAILURE() << "reading " << path << " did not throw";
  } catch (const pgm::ParseError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
    EXPECT_NE(what.find(detail), std::string::npos) << "expected '" << detail << "' in: " << what;
  }
}

// A read of a damaged file either fails cleanly or gives a mesh that keeps every invariant.
void expect_clean_outcome(const std::filesystem::path& path) {
  try {
    const TriMesh m = read_in_metres(path);
    ASSERT_GT(m.num_vertices(), 0);
    ASSERT_GT(m.num_faces(), 0);
    ASSERT_TRUE(m.V.allFinite());
    ASSERT_GE(m.F.minCoeff(), 0);
    ASSERT_LT(m.F.maxCoeff(), m.num_vertices());
    if (!m.group_of_face.empty()) {
      ASSERT_EQ(m.group_of_face.size(), static_cast<std::size_t>(m.num_faces()));
      for (const int g : m.group_of_face)
        ASSERT_LT(static_cast<std::size_t>(g), m.group_names.size());
    }
  } catch (const pgm::Error&) {
    // a clean refusal
  }
}

// The coordinates of the `which`-th line starting "v " (0-based), parsed here independently.
Eigen::Vector3d obj_vertex_line(const std::filesystem::path& path, std::size_t which) {
  std::ifstream in(path);
  std::string line;
  std::size_t seen = 0;
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) != 0) continue;
    if (seen++ == which) {
      std::istringstream fields(line.substr(2));
      Eigen::Vector3d p;
      fields >> p.x() >> p.y() >> p.z();
      return p;
    }
  }
  ADD_FAILURE() << "no vertex line " << which;
  return Eigen::Vector3d::Zero();
}

TriMesh octahedron() {
  TriMesh m;
  m.V.resize(7, 3);
  m.V << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 5, 5, 5;  // vertex 6 unused
  // Counter-clockwise seen from outside.
  m.F = faces(
      {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}});
  return m;
}

// ---------------------------------------------------------------------------------------------
// The MakeHuman base mesh: facts from /work/shared/data/PROVENANCE.md and the file itself.

TEST(BaseMesh, ReadsWithTheFilesNumberingAndUnits) {
  SKIP_WITHOUT_DATA(kBaseMesh);
  const auto path = test_support::data_file(kBaseMesh);
  const TriMesh mesh = read_mesh(path);
  EXPECT_EQ(mesh.file_unit, LengthUnit::Decimetre);
  ASSERT_EQ(mesh.num_vertices(), 19158);
  EXPECT_EQ(mesh.num_faces(), 2 * 18486);  // all quads, two triangles each
  // Coordinates are read as doubles: only the scaling by 0.1 rounds.
  constexpr double kTolerance = 1e-15;
  EXPECT_TRUE(mesh.V.row(0).transpose().isApprox(0.1 * obj_vertex_line(path, 0), kTolerance));
  EXPECT_TRUE(
      mesh.V.row(19157).transpose().isApprox(0.1 * obj_vertex_line(path, 19157), kTolerance));
  EXPECT_DOUBLE_EQ(mesh.V(0, 0), -0.03492);
  // The first `f` line is "f 4849/... 1/... 2/... 4848/...": its fan, 0-based.
  EXPECT_EQ(mesh.F.row(0), Eigen::RowVector3i(4848, 0, 1));
  EXPECT_EQ(mesh.F.row(1), Eigen::RowVector3i(4848, 1, 4847));

  // All vertices span 16.95 dm in y (joint and helper geometry reach below the soles); the body
  // alone spans y from -8.168 to 8.491 dm.
  EXPECT_NEAR(registration::mesh_height(mesh), 1.6946, 1e-3);
  EXPECT_NEAR(mesh.V.col(1).maxCoeff() - mesh.V.col(1).minCoeff(), 1.6946, 1e-3);
  const Eigen::Vector3d body_min(-0.4963, -0.8168, -0.1015), body_max(0.4963, 0.8491, 0.3215);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (int v = 0; v < 13380; ++v) {
    lo = lo.cwiseMin(mesh.V.row(v).transpose());
    hi = hi.cwiseMax(mesh.V.row(v).transpose());
  }
  EXPECT_LT((lo - body_min).cwiseAbs().maxCoeff(), 1e-4);  // PROVENANCE gives 3 decimals of dm
  EXPECT_LT((hi - body_max).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(BaseMesh, GroupsMatchTheFile) {
  SKIP_WITHOUT_DATA(kBaseMesh);
  const TriMesh mesh = read_mesh(test_support::data_file(kBaseMesh));
  ASSERT_EQ(mesh.group_names.size(), 139u);  // 172 `g` lines, 139 distinct names
  EXPECT_EQ(mesh.group_names[0], "body");
  EXPECT_EQ(mesh.group_names[1], "helper-tights");
  ASSERT_EQ(mesh.group_of_face.size(), static_cast<std::size_t>(mesh.num_faces()));
  // Body = the first 13378 quads = the first 26756 triangles.
  for (int f = 0; f < mesh.num_faces(); ++f)
    ASSERT_EQ(mesh.group_of_face[static_cast<std::size_t>(f)] == 0, f < 26756) << f;

  std::vector<int> expected(13380);
  std::iota(expected.begin(), expected.end(), 0);
  EXPECT_EQ(registration::vertices_of_groups(mesh, {"body"}), expected);

  const auto helpers = registration::vertices_of_groups(mesh, {"helper-l-eye", "helper-r-eye"});
  EXPECT_FALSE(helpers.empty());
  EXPECT_GE(helpers.front(), 13380);
  EXPECT_TRUE(std::is_sorted(helpers.begin(), helpers.end()));
  EXPECT_EQ(std::adjacent_find(helpers.begin(), helpers.end()), helpers.end());

  // Every vertex of base.obj is used by some face.
  EXPECT_EQ(registration::vertices_of_groups(mesh, {}).size(), 19158u);

  try {
    registration::vertices_of_groups(mesh, {"body", "torso"});
    ADD_FAILURE() << "unknown group accepted";
  } catch (const pgm::Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'torso'"), std::string::npos) << what;
    EXPECT_NE(what.find("body"), std::string::npos) << what;
  }
}

TEST(BaseMesh, NormalsAreUnitAndOutward) {
  SKIP_WITHOUT_DATA(kBaseMesh);
  TriMesh mesh = read_mesh(test_support::data_file(kBaseMesh));
  const Eigen::MatrixX3d normals = registration::vertex_normals(mesh);
  ASSERT_EQ(normals.rows(), mesh.num_vertices());
  for (int v = 0; v < mesh.num_vertices(); ++v)
    ASSERT_NEAR(normals.row(v).norm(), 1.0, 1e-9) << v;  // every vertex is used

  constexpr int kBody = 13380;
  const Eigen::RowVector3d centroid = mesh.V.topRows(kBody).colwise().mean();
  int outward = 0;
  double mean_dot = 0.0;
  for (int v = 0; v < kBody; ++v) {
    const double d = normals.row(v).dot(mesh.V.row(v) - centroid);
    outward += d > 0;
    mean_dot += d / kBody;
  }
  // Only "most": the centroid sits at chest height, so on the long legs and on the inner sides
  // of arms and thighs the offset to it is nearly tangent or faces the body (58.6% by a
  // separate Python check). An inward-wound mesh would give 41%.
  EXPECT_GT(outward, kBody / 2);
  EXPECT_GT(mean_dot, 0.0);

  // The sharper checks. (1) The signed volume of the body surface is positive and that of a
  // person (0.0549 m^3 from the quads by a separate Python sum; the body has small openings at
  // the eyes and mouth, so this is not exactly its volume).
  mesh.F.conservativeResize(26756, 3);
  double volume = 0.0;
  for (int f = 0; f < mesh.num_faces(); ++f)
    volume +=
        mesh.V.row(mesh.F(f, 0)).dot(mesh.V.row(mesh.F(f, 1)).cross(mesh.V.row(mesh.F(f, 2)))) / 6;
  EXPECT_NEAR(volume, 0.0549, 1e-3);
  // (2) At the body's extreme vertex along each axis, the normal points along that axis.
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::Index top = 0, bottom = 0;
    mesh.V.topRows(kBody).col(axis).maxCoeff(&top);
    mesh.V.topRows(kBody).col(axis).minCoeff(&bottom);
    EXPECT_GT(normals(top, axis), 0.5) << "axis " << axis;
    EXPECT_LT(normals(bottom, axis), -0.5) << "axis " << axis;
  }
}

TEST(BaseMesh, ObjRoundTripKeepsEverything) {
  SKIP_WITHOUT_DATA(kBaseMesh);
  const TriMesh mesh = read_mesh(test_support::data_file(kBaseMesh));
  const auto dir = test_support::temp_dir("mesh-base-roundtrip");
  registration::write_obj(dir / "copy.obj", mesh);
  const TriMesh back = read_in_metres(dir / "copy.obj");
  EXPECT_EQ(back.V, mesh.V);  // shortest round-trip text: exact
  EXPECT_EQ(back.F, mesh.F);
  EXPECT_EQ(back.group_names, mesh.group_names);
  EXPECT_EQ(back.group_of_face, mesh.group_of_face);
  std::filesystem::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// Small OBJ files written here.

TEST(ObjReader, FansPolygonsAndKeepsVertexOrder) {
  const auto dir = test_support::temp_dir("mesh-obj-fan");
  const auto path = write_file(dir / "poly.obj",
                               "# a quad, a pentagon and a triangle; vertex 6 is unused\n"
                               "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\nv 9 9 9\n"
                               "v 3 0.5 0\n"
                               "f 1 2 3 4\n"
                               "f 2 5 8 6 3\n"
                               "f 4 3 6\n");
  const TriMesh m = read_in_metres(path);
  ASSERT_EQ(m.num_vertices(), 8);
  EXPECT_EQ(m.V.row(6), Eigen::RowVector3d(9, 9, 9));
  EXPECT_EQ(m.V.row(7), Eigen::RowVector3d(3, 0.5, 0));
  EXPECT_EQ(m.F, faces({{0, 1, 2}, {0, 2, 3}, {1, 4, 7}, {1, 7, 5}, {1, 5, 2}, {3, 2, 5}}));
  EXPECT_TRUE(m.group_names.empty());  // no `g` lines
  EXPECT_TRUE(m.group_of_face.empty());
  EXPECT_EQ(registration::vertices_of_groups(m, {}), (std::vector<int>{0, 1, 2, 3, 4, 5, 7}));
  EXPECT_EQ(m.file_unit, LengthUnit::Metre);
  std::filesystem::remove_all(dir);
}

TEST(ObjReader, ResolvesRelativeIndicesAndTextureNormalReferences) {
  const auto dir = test_support::temp_dir("mesh-obj-relative");
  const auto path = write_file(dir / "rel.obj",
                               "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
                               "vt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\n"
                               "f -3/1/1 -2/2/1 -1/3/1\n"
                               "v 1 1 0\n"
                               "f 2//1 -1//1 3//1\n"
                               "f +1/1 2/2 -1/3\r\n");  // an explicit '+' and a CRLF line end
  const TriMesh m = read_in_metres(path);
  EXPECT_EQ(m.F, faces({{0, 1, 2}, {1, 3, 2}, {0, 1, 3}}));
  std::filesystem::remove_all(dir);
}

TEST(ObjReader, MergesGroupsThatShareAName) {
  const auto dir = test_support::temp_dir("mesh-obj-groups");
  const auto path = write_file(dir / "groups.obj",
                               "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 2 2 0\n"
                               "f 1 2 3\n"  // before any g: "default"
                               "g left\nf 2 4 3\n"
                               "g right\nf 4 5 3 1\n"  // two triangles
                               "usemtl skin\n"
                               "g left\nf 1 2 4\n"  // back to "left"
                               "o thing\nf 3 4 5\n");
  const TriMesh m = read_in_metres(path);
  EXPECT_EQ(m.group_names, (std::vector<std::string>{"default", "left", "right", "thing"}));
  EXPECT_EQ(m.group_of_face, (std::vector<int>{0, 1, 2, 2, 1, 3}));
  EXPECT_EQ(m.F, faces({{0, 1, 2}, {1, 3, 2}, {3, 4, 2}, {3, 2, 0}, {0, 1, 3}, {2, 3, 4}}));
  EXPECT_EQ(registration::vertices_of_groups(m, {"left"}), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(registration::vertices_of_groups(m, {"thing", "default"}),
            (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_THROW(registration::vertices_of_groups(m, {"Left"}), pgm::Error);  // names are exact
  std::filesystem::remove_all(dir);
}

TEST(ObjReader, ChoosesTheUnitFromTheHeight) {
  const auto dir = test_support::temp_dir("mesh-obj-units");
  const std::string tall = "v 0 0 0\nv 10 0 0\nv 0 170 0\nf 1 2 3\n";  // 170 units tall
  const auto path = write_file(dir / "tall.obj", tall);
  const TriMesh cm = read_mesh(path);
  EXPECT_EQ(cm.file_unit, LengthUnit::Centimetre);
  EXPECT_DOUBLE_EQ(registration::mesh_height(cm), 1.7);
  const TriMesh mm = read_mesh(path, MeshReadOptions{LengthUnit::Millimetre});
  EXPECT_DOUBLE_EQ(registration::mesh_height(mm), 0.17);
  EXPECT_EQ(mm.file_unit, LengthUnit::Millimetre);

  // 30 units: no unit makes that 1-2.5 m, so Auto must refuse (naming the file).
  const auto odd = write_file(dir / "odd.obj", "v 0 0 0\nv 30 0 0\nv 0 1 0\nf 1 2 3\n");
  try {
    read_mesh(odd);
    ADD_FAILURE() << "no unit fits, yet the read succeeded";
  } catch (const pgm::Error& e) {
    EXPECT_NE(std::string(e.what()).find(odd.string()), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(read_mesh(odd, MeshReadOptions{LengthUnit::Centimetre}));
  std::filesystem::remove_all(dir);
}

TEST(ObjReader, RefusesBadFilesNamingThem) {
  const auto dir = test_support::temp_dir("mesh-obj-bad");
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  expect_parse_error(dir / "missing.obj", "cannot open");
  std::filesystem::create_directories(dir / "folder.obj");
  expect_parse_error(dir / "folder.obj", "directory");
  expect_parse_error(write_file(dir / "empty.obj", ""), "no vertices");
  expect_parse_error(write_file(dir / "points.obj", tri), "no faces");
  expect_parse_error(write_file(dir / "truncated.obj", tri + "f 1 2 3\nv 0.5 0."), "coordinates");
  expect_parse_error(write_file(dir / "garbage.obj", std::string("\x7f"
                                                                 "ELF\x02\x01\0\0garbage",
                                                                 14)),
                     "NUL");
  expect_parse_error(write_file(dir / "words.obj", "v one two three\nf 1 1 1\n"), "not a finite");
  expect_parse_error(write_file(dir / "range.obj", tri + "f 1 2 4\n"), "vertex 4");
  expect_parse_error(write_file(dir / "forward.obj", "f 1 2 3\n" + tri + "f 1 2 9\n"), "vertex 9");
  expect_parse_error(write_file(dir / "zero.obj", tri + "f 0 1 2\n"), "index 0");
  expect_parse_error(write_file(dir / "relative.obj", tri + "f -1 -2 -4\n"), "relative");
  expect_parse_error(write_file(dir / "nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"), ":2:");
  expect_parse_error(write_file(dir / "inf.obj", "v 0 0 0\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n"),
                     "finite");
  expect_parse_error(write_file(dir / "huge.obj", "v 0 0 0\nv 1e999 0 0\nv 0 1 0\nf 1 2 3\n"),
                     "finite");
  expect_parse_error(write_file(dir / "overflow.obj", tri + "f 1 2 4294967299\n"), "bad vertex");
  expect_parse_error(write_file(dir / "suffix.obj", tri + "f 1 2 3x\n"), "bad vertex");
  expect_parse_error(write_file(dir / "edge.obj", tri + "f 1 2\n"), "2 vertices");
  // tinyobjloader keeps a polygon's size in a byte: a 300-gon must be refused, not garbled.
  std::string big = tri + "f";
  for (int k = 0; k < 300; ++k) big += " " + std::to_string(1 + k % 3);
  expect_parse_error(write_file(dir / "big.obj", big + "\n"), "at most 255");
  // tinyobjloader's own complaints are passed on (a zero texture index).
  expect_parse_error(write_file(dir / "vt.obj", tri + "vt 0 0\nf 1/0 2/1 3/1\n"), "tinyobjloader");
  std::filesystem::remove_all(dir);
}

// Truncations and byte flips of a small OBJ: every read succeeds cleanly or throws pgm::Error
// (meant to run under AddressSanitizer too).
TEST(ObjReader, SurvivesTruncationAndByteFlips) {
  const auto dir = test_support::temp_dir("mesh-obj-fuzz");
  const std::string text =
      "# fuzz\nv 0 0 0\nv 1.5 0 0\nv 1 1 -2e-1\nv 0 1 0\nvt 0 0\nvt 1 1\nvn 0 0 1\n"
      "g a b\nf 1/1/1 2/2/1 3/1/1 4/2/1\ng c\nf -1 -2 -3\ns 1\nusemtl m\nf 2//1 3//1 4//1\n"
      "o last\nl 1 2\np 3\nf 4 1 2\n";
  const auto path = dir / "fuzz.obj";
  for (std::size_t n = 0; n <= text.size(); ++n) {
    write_file(path, text.substr(0, n));
    expect_clean_outcome(path);
  }
  std::mt19937 rng(20240521);
  std::uniform_int_distribution<std::size_t> at(0, text.size() - 1);
  const std::string alphabet = "vfgo/-+.e0123456789 \t\r\n#nai\0\xff";
  std::uniform_int_distribution<std::size_t> pick(0, alphabet.size() - 1);
  std::uniform_int_distribution<int> any_byte(0, 255);
  for (int trial = 0; trial < 2000; ++trial) {
    std::string damaged = text;
    for (int k = 0; k < 1 + trial % 3; ++k)
      damaged[at(rng)] = trial % 2 ? alphabet[pick(rng)] : static_cast<char>(any_byte(rng));
    write_file(path, damaged);
    expect_clean_outcome(path);
  }
  std::filesystem::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// PLY, the project's own reader.

const char* kPlyHeader =
    "ply\nformat ascii 1.0\ncomment a quad, a pentagon; vertex 5 unused\n"
    "element vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
    "property float nx\nproperty uchar red\n"
    "element edge 1\nproperty int vertex1\nproperty int vertex2\n"
    "element face 2\nproperty list uchar int vertex_indices\nproperty list uchar float texcoord\n"
    "end_header\n";

const Eigen::MatrixX3i kPlyFaces = faces({{0, 1, 2}, {0, 2, 3}, {1, 4, 7}, {1, 7, 6}, {1, 6, 2}});

// The same mesh as kPlyHeader's, in a binary byte order.
std::string binary_ply(bool big_endian) {
  std::string out =
      std::string("ply\nformat ") + (big_endian ? "binary_big_endian" : "binary_little_endian") +
      " 1.0\nelement vertex 8\nproperty double x\nproperty float y\nproperty "
      "short z\nelement face 2\nproperty list uchar uint vertex_indices\nend_header\n";
  const auto put = [&](const auto value) {
    char raw[sizeof value];
    std::memcpy(raw, &value, sizeof value);
    if (big_endian) std::reverse(raw, raw + sizeof value);  // this test runs on little endian
    out.append(raw, sizeof value);
  };
  const double xs[8] = {0, 1, 1, 0, 2, 9, 2, 3};
  const float ys[8] = {0, 0, 1, 1, 0, 9, 1, 0.5f};
  for (int v = 0; v < 8; ++v) {
    put(xs[v]);
    put(ys[v]);
    put(static_cast<std::int16_t>(v == 5 ? -9 : 0));
  }
  put(static_cast<std::uint8_t>(4));
  for (const std::uint32_t i : {0u, 1u, 2u, 3u}) put(i);
  put(static_cast<std::uint8_t>(5));
  for (const std::uint32_t i : {1u, 4u, 7u, 6u, 2u}) put(i);
  return out;
}

TEST(PlyReader, ReadsAsciiInFileOrderSkippingOtherData) {
  const auto dir = test_support::temp_dir("mesh-ply-ascii");
  const auto path = write_file(dir / "poly.ply", std::string(kPlyHeader) +
                                                     "0 0 0 1 255\n1 0 0 1 0\n1 1 0 1 0\n"
                                                     "0 1 0 1 0\n2 0 0 1 0\n9 9 -9 1 0\n"
                                                     "2 1 0 1 0\n3 0.5 0 1 0\n"
                                                     "0 1\n"
                                                     "4 0 1 2 3 0\n"
                                                     "5 1 4 7 6 2 2 0.5 0.5\n");
  const TriMesh m = read_in_metres(path);
  ASSERT_EQ(m.num_vertices(), 8);
  EXPECT_EQ(m.V.row(5), Eigen::RowVector3d(9, 9, -9));
  EXPECT_EQ(m.V.row(7), Eigen::RowVector3d(3, 0.5, 0));
  EXPECT_EQ(m.F, kPlyFaces);
  EXPECT_TRUE(m.group_names.empty());
  std::filesystem::remove_all(dir);
}

TEST(PlyReader, ReadsBinaryInBothByteOrders) {
  ASSERT_EQ(std::endian::native, std::endian::little)
      << "binary_ply() assumes a little-endian host";
  const auto dir = test_support::temp_dir("mesh-ply-binary");
  for (const bool big : {false, true}) {
    const TriMesh m = read_in_metres(write_file(dir / "b.ply", binary_ply(big)));
    ASSERT_EQ(m.num_vertices(), 8) << big;
    EXPECT_EQ(m.V.row(5), Eigen::RowVector3d(9, 9, -9)) << big;
    EXPECT_EQ(m.V.row(7), Eigen::RowVector3d(3, 0.5, 0)) << big;
    EXPECT_EQ(m.F, kPlyFaces) << big;
  }
  // Found by its first line whatever it is called; assimp would not be asked.
  const TriMesh named_oddly = read_in_metres(write_file(dir / "b.mesh", binary_ply(false)));
  EXPECT_EQ(named_oddly.F, kPlyFaces);
  std::filesystem::remove_all(dir);
}

TEST(PlyReader, RefusesBadFilesNamingThem) {
  const auto dir = test_support::temp_dir("mesh-ply-bad");
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const std::string verts = "0 0 0\n1 0 0\n0 1 0\n";
  expect_parse_error(
      write_file(dir / "ok.ply", head + verts + "3 0 1 2\n").parent_path() / "no.ply",
      "cannot open");
  EXPECT_NO_THROW(read_in_metres(dir / "ok.ply"));
  // The case assimp 5.2 misreads: one vertex line missing.
  expect_parse_error(write_file(dir / "short.ply", head + "0 0 0\n1 0 0\n3 0 1 2\n"), "values");
  expect_parse_error(write_file(dir / "cut.ply", head + verts), "file ends");
  expect_parse_error(write_file(dir / "nan.ply", head + "0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n"),
                     ":11:");
  expect_parse_error(write_file(dir / "word.ply", head + "0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n"),
                     "number");
  expect_parse_error(write_file(dir / "range.ply", head + verts + "3 0 1 3\n"), "vertex 3");
  expect_parse_error(write_file(dir / "negative.ply", head + verts + "3 0 1 -1\n"), "vertex -1");
  expect_parse_error(write_file(dir / "edge.ply", head + verts + "2 0 1\n"), "2 vertices");
  expect_parse_error(write_file(dir / "extra.ply", head + verts + "3 0 1 2\n3 0 1 2\n"),
                     "after the last");
  expect_parse_error(write_file(dir / "uchar.ply", head + verts + "300 0 1 2\n"), "uint8");
  expect_parse_error(write_file(dir / "magic.ply", "plyx\n" + head), "not a PLY");
  expect_parse_error(write_file(dir / "noend.ply", "ply\nformat ascii 1.0\nelement vertex 3\n"),
                     "end_header");
  const std::string xyz = "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  expect_parse_error(
      write_file(dir / "count.ply",
                 "ply\nformat ascii 1.0\nelement vertex 2000000000" + xyz + "0 0 0\n"),
      "too short");
  expect_parse_error(write_file(dir / "huge-count.ply",
                                "ply\nformat ascii 1.0\nelement vertex 99999999999999" + xyz),
                     ":3: element 'vertex' has 99999999999999 instances");
  expect_parse_error(write_file(dir / "type.ply",
                                "ply\nformat ascii 1.0\nelement vertex 1\n"
                                "property float128 x\nend_header\n"),
                     "unknown type");
  expect_parse_error(write_file(dir / "noz.ply",
                                "ply\nformat ascii 1.0\nelement vertex 1\n"
                                "property float x\nproperty float y\nend_header\n0 0\n"),
                     "x, y or z");
  // Binary: the truncation assimp 5.2 loops on, and a wrong count.
  const std::string binary = binary_ply(false);
  expect_parse_error(write_file(dir / "cut-binary.ply", binary.substr(0, binary.size() - 7)),
                     "byte offset");
  expect_parse_error(write_file(dir / "long-binary.ply", binary + "\x01\x02"), "after the last");
  std::filesystem::remove_all(dir);
}

// Issue 14, found by libFuzzer: in binary an element without properties takes no bytes, so the
// size check let a count of 9e18 through and the reader looped that many times (a 77-byte file
// hung it). Counts beyond what int indexes are refused at the header line; a property-less
// element within that bound is skipped without a loop.
TEST(PlyReader, EmptyElementsWithHugeCountsFailFastOrAreSkipped) {
  const auto dir = test_support::temp_dir("mesh-ply-empty-element");
  const auto start = std::chrono::steady_clock::now();
  const std::string fuzzed =
      "ply\nformat binary_little_endian 1.0\nelement e 9000000000000000000\nend_header\n";
  ASSERT_EQ(fuzzed.size(), 77u);
  expect_parse_error(write_file(dir / "fuzzed.ply", fuzzed), ":3: element 'e' has");
  // The same element inside an otherwise valid binary mesh, before and after the vertices.
  const std::string mesh = binary_ply(false);
  const std::size_t vertex_at = mesh.find("element vertex");
  const std::string before =
      mesh.substr(0, vertex_at) + "element e 9000000000000000000\n" + mesh.substr(vertex_at);
  expect_parse_error(write_file(dir / "before.ply", before), "more than the 2147483647");
  const std::size_t end_at = mesh.find("end_header");
  const std::string after =
      mesh.substr(0, end_at) + "element e 9000000000000000000\n" + mesh.substr(end_at);
  expect_parse_error(write_file(dir / "after.ply", after), "this reader supports");
  // Within the bound the element holds nothing and the mesh reads as without it.
  const std::string allowed =
      mesh.substr(0, vertex_at) + "element e 2147483647\n" + mesh.substr(vertex_at);
  EXPECT_EQ(read_in_metres(write_file(dir / "allowed.ply", allowed)).F, kPlyFaces);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
  std::filesystem::remove_all(dir);
}

TEST(PlyReader, SurvivesTruncationAndByteFlips) {
  const auto dir = test_support::temp_dir("mesh-ply-fuzz");
  const auto path = dir / "fuzz.ply";
  const std::string ascii = std::string(kPlyHeader) +
                            "0 0 0 1 255\n1 0 0 1 0\n1 1 0 1 0\n0 1 0 1 0\n2 0 0 1 0\n9 9 -9 1 0\n"
                            "2 1 0 1 0\n3 0.5 0 1 0\n0 1\n4 0 1 2 3 0\n5 1 4 7 6 2 2 0.5 0.5\n";
  std::mt19937 rng(7);
  for (const std::string& text : {ascii, binary_ply(false), binary_ply(true)}) {
    for (std::size_t n = 0; n <= text.size(); ++n) {
      write_file(path, text.substr(0, n));
      expect_clean_outcome(path);
    }
    std::uniform_int_distribution<std::size_t> at(0, text.size() - 1);
    std::uniform_int_distribution<int> any_byte(0, 255);
    for (int trial = 0; trial < 1000; ++trial) {
      std::string damaged = text;
      for (int k = 0; k < 1 + trial % 3; ++k) damaged[at(rng)] = static_cast<char>(any_byte(rng));
      write_file(path, damaged);
      expect_clean_outcome(path);
    }
  }
  std::filesystem::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// assimp formats.

TEST(AssimpReader, GltfKeepsAccessorOrderAndAppliesTheNodeTransform) {
  const auto dir = test_support::temp_dir("mesh-gltf");
  // 4 float3 positions then 6 ushort indices, base64 in a data URI (60 bytes).
  std::string buffer;
  const float positions[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  const std::uint16_t indices[6] = {2, 1, 0, 3, 2, 0};
  buffer.append(reinterpret_cast<const char*>(positions), sizeof positions);
  buffer.append(reinterpret_cast<const char*>(indices), sizeof indices);
  static const char* kB64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string b64;
  for (std::size_t i = 0; i < buffer.size(); i += 3) {
    std::uint32_t n = static_cast<unsigned char>(buffer[i]) << 16;
    if (i + 1 < buffer.size()) n |= static_cast<unsigned char>(buffer[i + 1]) << 8;
    if (i + 2 < buffer.size()) n |= static_cast<unsigned char>(buffer[i + 2]);
    b64 += kB64[(n >> 18) & 63];
    b64 += kB64[(n >> 12) & 63];
    b64 += i + 1 < buffer.size() ? kB64[(n >> 6) & 63] : '=';
    b64 += i + 2 < buffer.size() ? kB64[n & 63] : '=';
  }
  const std::string gltf =
      R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
          "nodes": [{"mesh": 0, "translation": [0, 1, 0]}],
          "meshes": [{"name": "plate",
                      "primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
          "buffers": [{"byteLength": 60,
                       "uri": "data:application/octet-stream;base64,)" +
      b64 + R"("}],
          "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
                          {"buffer": 0, "byteOffset": 48, "byteLength": 12}],
          "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                         "min": [0, 0, 0], "max": [1, 1, 0]},
                        {"bufferView": 1, "componentType": 5123, "count": 6,
                         "type": "SCALAR"}]})";
  const TriMesh m = read_in_metres(write_file(dir / "plate.gltf", gltf));
  ASSERT_EQ(m.num_vertices(), 4);
  Eigen::MatrixX3d expected(4, 3);
  expected << 0, 1, 0, 1, 1, 0, 1, 2, 0, 0, 2, 0;
  EXPECT_EQ(m.V, expected);
  EXPECT_EQ(m.F, faces({{2, 1, 0}, {3, 2, 0}}));
  EXPECT_EQ(m.group_names, std::vector<std::string>{"plate"});
  EXPECT_EQ(m.group_of_face, (std::vector<int>{0, 0}));
  std::filesystem::remove_all(dir);
}

TEST(AssimpReader, StlComesBackWithOneVertexPerCorner) {
  const auto dir = test_support::temp_dir("mesh-stl");
  const auto path = write_file(dir / "two.stl",
                               "solid two\n"
                               "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                               "vertex 1 1 0\nendloop\nendfacet\n"
                               "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 1 0\n"
                               "vertex 0 1 0\nendloop\nendfacet\nendsolid two\n");
  const TriMesh m = read_in_metres(path);
  // STL stores no shared vertices: what the header documents, three per triangle.
  EXPECT_EQ(m.num_vertices(), 6);
  EXPECT_EQ(m.F, faces({{0, 1, 2}, {3, 4, 5}}));
  EXPECT_EQ(m.V.row(4), Eigen::RowVector3d(1, 1, 0));
  expect_parse_error(write_file(dir / "junk.stl", "solid x\nfacet nonsense\n"), "");
  expect_parse_error(dir / "absent.fbx", "cannot open");
  std::filesystem::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// Normals, height, groups on meshes built here.

TEST(MeshQueries, NormalsOfAnOctahedronPointAtItsVertices) {
  const TriMesh m = octahedron();
  const Eigen::MatrixX3d n = registration::vertex_normals(m);
  // Each vertex has four congruent faces around it: the normal is the vertex direction.
  for (int v = 0; v < 6; ++v)
    EXPECT_TRUE(n.row(v).isApprox(m.V.row(v), 1e-12)) << v << ": " << n.row(v);
  EXPECT_EQ(n.row(6), Eigen::RowVector3d::Zero());  // unused
}

TEST(MeshQueries, NormalsWeighFacesByArea) {
  // Two triangles sharing edge 0-1, at right angles: face (0 2 1) in the z = 0 plane with area 1
  // and normal +z, face (0 1 3) in the x = 0 plane with area 2 and normal -x. At the shared
  // vertices the area-weighted normal is normalise(1 * (0, 0, 1) + 2 * (-1, 0, 0)).
  TriMesh m;
  m.V.resize(4, 3);
  m.V << 0, 0, 0, 0, 2, 0, 1, 0, 0, 0, 0, -2;
  m.F = faces({{0, 2, 1}, {0, 1, 3}});
  const Eigen::MatrixX3d n = registration::vertex_normals(m);
  const Eigen::RowVector3d shared = Eigen::RowVector3d(-2, 0, 1).normalized();
  EXPECT_TRUE(n.row(0).isApprox(shared, 1e-12)) << n.row(0);
  EXPECT_TRUE(n.row(1).isApprox(shared, 1e-12)) << n.row(1);
  EXPECT_TRUE(n.row(2).isApprox(Eigen::RowVector3d(0, 0, 1), 1e-12)) << n.row(2);
  EXPECT_TRUE(n.row(3).isApprox(Eigen::RowVector3d(-1, 0, 0), 1e-12)) << n.row(3);
}

TEST(MeshQueries, HeightIsTheLongestSide) {
  TriMesh m = octahedron();
  m.V.row(6) << 0, 0, 0;
  m.V.col(1) *= 3.0;  // y spans [-3, 3]
  EXPECT_DOUBLE_EQ(registration::mesh_height(m), 6.0);
  EXPECT_DOUBLE_EQ(registration::mesh_height(TriMesh{}), 0.0);
}

TEST(MeshQueries, GroupQueriesNeedGroups) {
  const TriMesh m = octahedron();
  EXPECT_EQ(registration::vertices_of_groups(m, {}), (std::vector<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_THROW(registration::vertices_of_groups(m, {"body"}), pgm::Error);
  TriMesh broken = m;
  broken.F(0, 0) = 7;
  EXPECT_THROW(registration::vertex_normals(broken), pgm::Error);
  EXPECT_THROW(registration::vertices_of_groups(broken, {}), pgm::Error);
}

// ---------------------------------------------------------------------------------------------
// VertexIndex against brute force.

struct RandomCloud {
  TriMesh mesh;
  std::vector<int> candidates;
};

RandomCloud random_cloud(int num_vertices, int num_candidates, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> coord(-1.0, 1.0);
  RandomCloud c;
  c.mesh.V.resize(num_vertices, 3);
  for (int v = 0; v < num_vertices; ++v)
    c.mesh.V.row(v) << coord(rng), coord(rng), 0.3 * coord(rng);
  std::vector<int> all(static_cast<std::size_t>(num_vertices));
  std::iota(all.begin(), all.end(), 0);
  std::shuffle(all.begin(), all.end(), rng);  // candidates in no particular order
  c.candidates.assign(all.begin(), all.begin() + num_candidates);
  return c;
}

TEST(VertexIndex, NearestAndRadiusMatchBruteForce) {
  const RandomCloud c = random_cloud(3000, 1700, 11);
  const registration::VertexIndex index(c.mesh, c.candidates);
  EXPECT_EQ(index.candidates(), c.candidates);
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> coord(-1.2, 1.2);
  for (int q = 0; q < 400; ++q) {
    const Eigen::Vector3d p(coord(rng), coord(rng), coord(rng));
    // Brute force over the candidates (random doubles: ties, and distances equal to the radius,
    // have probability zero).
    const double radius = q % 4 == 0 ? 0.0 : 0.05 * (q % 7);
    int best = -1;
    double best_distance = std::numeric_limits<double>::infinity();
    std::vector<std::pair<double, int>> inside;
    for (const int v : c.candidates) {
      const double d = (c.mesh.V.row(v).transpose() - p).norm();
      if (d < best_distance) {
        best_distance = d;
        best = v;
      }
      if (d < radius) inside.emplace_back(d, v);
    }
    ASSERT_EQ(index.nearest(p), best) << q;
    std::sort(inside.begin(), inside.end());
    std::vector<int> expected;
    for (const auto& [d, v] : inside) expected.push_back(v);
    ASSERT_EQ(index.within(p, radius), expected) << q << " radius " << radius;
  }
  // A query exactly at a candidate finds it at distance 0 (and nothing within radius 0).
  const int some = c.candidates[17];
  EXPECT_EQ(index.nearest(c.mesh.V.row(some).transpose()), some);
  EXPECT_TRUE(index.within(c.mesh.V.row(some).transpose(), 0.0).empty());
}

TEST(VertexIndex, OutlivesTheMeshAndMoves) {
  RandomCloud c = random_cloud(200, 50, 3);
  registration::VertexIndex index(c.mesh, c.candidates);
  const Eigen::Vector3d p(0.1, 0.2, 0.0);
  const int before = index.nearest(p);
  EXPECT_NE(std::find(c.candidates.begin(), c.candidates.end(), before), c.candidates.end());
  c.mesh.V.setZero();  // the index keeps its own copy
  registration::VertexIndex moved(std::move(index));
  EXPECT_EQ(moved.nearest(p), before);
  registration::VertexIndex other(octahedron(), {0, 1});
  other = std::move(moved);
  EXPECT_EQ(other.nearest(p), before);
}

TEST(VertexIndex, RefusesBadCandidatesAndQueries) {
  const TriMesh m = octahedron();
  EXPECT_THROW(registration::VertexIndex(m, {0, 7}), pgm::Error);
  EXPECT_THROW(registration::VertexIndex(m, {-1}), pgm::Error);
  EXPECT_THROW(registration::VertexIndex(m, {2, 3, 2}), pgm::Error);
  const registration::VertexIndex empty(m, {});
  EXPECT_THROW(empty.nearest(Eigen::Vector3d::Zero()), pgm::Error);
  EXPECT_TRUE(empty.within(Eigen::Vector3d::Zero(), 1.0).empty());
  const registration::VertexIndex index(m, {5, 4, 3});
  EXPECT_EQ(index.nearest(Eigen::Vector3d(0, 0, 3)), 4);
  EXPECT_THROW(index.nearest(Eigen::Vector3d(std::nan(""), 0, 0)), pgm::Error);
  EXPECT_THROW(index.within(Eigen::Vector3d::Zero(), -1.0), pgm::Error);
  // All three at distance 1 from the origin: ties come in index order.
  EXPECT_EQ(index.within(Eigen::Vector3d::Zero(), 1.5), (std::vector<int>{3, 4, 5}));
}

// ---------------------------------------------------------------------------------------------
// Writers, read back.

TEST(MeshWriters, ObjRoundTripKeepsIndicesGroupsAndUnits) {
  const auto dir = test_support::temp_dir("mesh-write-obj");
  TriMesh m = octahedron();
  m.V *= 0.8123456789;  // digits that must survive
  m.group_names = {"top half", "bottom"};
  m.group_of_face = {0, 0, 0, 0, 1, 1, 1, 1};
  registration::write_obj(dir / "m.obj", m);
  const TriMesh back = read_in_metres(dir / "m.obj");
  EXPECT_EQ(back.V, m.V);
  EXPECT_EQ(back.F, m.F);
  EXPECT_EQ(back.group_names, m.group_names);
  EXPECT_EQ(back.group_of_face, m.group_of_face);

  registration::write_obj(dir / "cm.obj", m, LengthUnit::Centimetre);
  const TriMesh cm = read_mesh(dir / "cm.obj", MeshReadOptions{LengthUnit::Centimetre});
  EXPECT_TRUE(cm.V.isApprox(m.V, 1e-15));  // one multiply and one divide by 100
  EXPECT_NE(read_text(dir / "cm.obj").find("v 81.23456789 0 0\n"), std::string::npos);

  // Only the target is left in the folder: the temporary file was renamed.
  int files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 2);

  TriMesh bad = m;
  bad.group_names[1] = "two\twords";
  EXPECT_THROW(registration::write_obj(dir / "bad.obj", bad), pgm::Error);
  bad = m;
  bad.V(2, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(registration::write_obj(dir / "bad.obj", bad), pgm::Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.obj"));
  EXPECT_THROW(registration::write_obj(dir / "no-such-folder" / "m.obj", m), pgm::Error);
  std::filesystem::remove_all(dir);
}

TEST(MeshWriters, PlyHoldsTheMeshThenTheColouredPoints) {
  const auto dir = test_support::temp_dir("mesh-write-ply");
  const TriMesh m = octahedron();
  const std::vector<registration::ColouredPoint> points = {
      {Eigen::Vector3d(0.25, 0.5, -0.125), {255, 0, 0}}, {Eigen::Vector3d(1, 2, 3), {0, 128, 255}}};
  registration::write_ply(dir / "v.ply", m, points, LengthUnit::Millimetre);
  const TriMesh back = read_mesh(dir / "v.ply", MeshReadOptions{LengthUnit::Millimetre});
  ASSERT_EQ(back.num_vertices(), m.num_vertices() + 2);
  EXPECT_TRUE(back.V.topRows(7).isApprox(m.V, 1e-15));
  EXPECT_TRUE(back.V.row(7).isApprox(Eigen::RowVector3d(0.25, 0.5, -0.125), 1e-15));
  EXPECT_TRUE(back.V.row(8).isApprox(Eigen::RowVector3d(1, 2, 3), 1e-15));
  EXPECT_EQ(back.F, m.F);
  const std::string text = read_text(dir / "v.ply");
  EXPECT_NE(text.find("\n250 500 -125 255 0 0\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\n1000 2000 3000 0 128 255\n"), std::string::npos);
  EXPECT_NE(text.find("\n1000 0 0 190 190 190\n"), std::string::npos);
  EXPECT_NE(text.find("element face 8\n"), std::string::npos);
  EXPECT_THROW(registration::write_ply(dir / "auto.ply", m, points, LengthUnit::Auto), pgm::Error);
  std::filesystem::remove_all(dir);
}

}  // namespace

TEST(GlbWriter, AssimpReadsTheMeshAndOneSpherePerPoint) {
  const auto dir = test_support::temp_dir("mesh-glb");
  TriMesh mesh;
  mesh.V = (Eigen::MatrixX3d(4, 3) << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1).finished();
  mesh.F = (Eigen::MatrixX3i(4, 3) << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3).finished();
  const std::vector<LabelledPoint> points{{"LELB vertex 1", {1, 0, 0}, {40, 190, 60}},
                                          {"LELB prior vertex 2", {0, 1, 0}, {60, 110, 255}}};
  const auto path = dir / "scene.glb";
  write_glb(path, mesh, points, 0.05);
  // Read back through assimp's glTF importer: each mesh becomes a group, in order.
  const TriMesh back = read_mesh(path);
  ASSERT_EQ(back.group_names.size(), 3u);
  EXPECT_EQ(back.group_names[1], "LELB vertex 1");
  EXPECT_EQ(back.group_names[2], "LELB prior vertex 2");
  const Eigen::Index sphere = (back.num_vertices() - 4) / 2;
  ASSERT_GT(sphere, 0);
  EXPECT_EQ(back.num_vertices(), 4 + 2 * sphere);
  // The mesh comes first, in its order; each sphere's vertices lie 0.05 m from its point
  // (glTF stores floats: 1e-6 m).
  EXPECT_LT((back.V.topRows(4) - mesh.V).cwiseAbs().maxCoeff(), 1e-6);
  for (Eigen::Index v = 4; v < 4 + sphere; ++v)
    EXPECT_NEAR((back.V.row(v) - Eigen::RowVector3d(1, 0, 0)).norm(), 0.05, 1e-6);
  // A bad point leaves no file behind.
  const auto bad = dir / "bad.glb";
  EXPECT_THROW(write_glb(bad, mesh, {{"x", Eigen::Vector3d::Constant(NAN), {0, 0, 0}}}, 0.05),
               pgm::Error);
  EXPECT_THROW(write_glb(bad, mesh, points, 0.0), pgm::Error);
  EXPECT_FALSE(std::filesystem::exists(bad));
}
