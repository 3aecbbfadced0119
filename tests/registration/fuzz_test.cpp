// Damaged input files through every reader that `mocapreg info` uses (C3D, TRC, CSV, ASF, AMC,
// OBJ, PLY), via the file path as the tools read them: truncations at many lengths, seeded
// random bit flips, inserted and deleted bytes, and (for text) deleted, repeated, swapped and
// joined lines. Each damaged file must either read, giving a consistent result that
// describe_file also summarises, or throw pgm::Error: never a crash, a hang, an out-of-bounds
// read (run under AddressSanitizer) or another exception type.
//
// This adds to the fuzzing next to each reader's tests: c3d_test.cpp fuzzes parse_c3d in memory
// with truncations, bit flips and random bytes; mesh_test.cpp replaces random bytes in a small
// OBJ and PLY; skeleton_test.cpp replaces single bytes in the shared 35.asf/35_01.amc (skipped
// without the data). Here: generated files in every C3D processor, TRC and CSV, ASF and AMC that
// need no shared data (CRLF too), files as the project's writers produce them, and the damage
// kinds those tests lack. Seeds are fixed, so a failure names an input that can be rebuilt; after
// a crash the input that caused it is still in the fuzz folder under the temporary directory.

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "pgm/error.hpp"
#include "registration/file_info.hpp"
#include "registration/markers.hpp"
#include "registration/mesh.hpp"
#include "registration/result_io.hpp"
#include "registration/skeleton.hpp"
#include "registration/synth.hpp"
#include "test_support.hpp"

using namespace registration;

namespace {

std::string read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A new file each time: rewriting one in place makes ext4 flush it on close, which is slow.
void write_bytes(const std::filesystem::path& path, const std::string& bytes) {
  std::filesystem::remove(path);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// std::mt19937's sequence is fixed by the standard (the distributions' are not), so the damage
// is the same with every standard library.
class Random {
 public:
  explicit Random(unsigned seed) : engine_(seed) {}
  std::size_t below(std::size_t n) { return n ? engine_() % n : 0; }

 private:
  std::mt19937 engine_;
};

// Reads damaged copies of one file. `read` reads the file at the path it is given and checks the
// result (throwing pgm::Error is the reader rejecting the file); after a successful read the file
// is also described, which must then succeed.
class Fuzzer {
 public:
  using Read = std::function<void(const std::filesystem::path&)>;
  Fuzzer(const std::filesystem::path& dir, const std::string& file_name, Read read,
         std::filesystem::path asf = {})
      : path_(dir / file_name), read_(std::move(read)), asf_(std::move(asf)) {}

  // True when the damaged bytes read; `how` says what was done, for a failure message.
  bool attempt(const std::string& bytes, const std::string& how) {
    write_bytes(path_, bytes);
    try {
      read_(path_);
    } catch (const pgm::Error&) {
      ++rejected_;
      return false;
    } catch (const std::exception& e) {
      ADD_FAILURE() << path_.filename() << " " << how << ": non-pgm exception: " << e.what();
      ++rejected_;
      return false;
    }
    ++read_count_;
    try {
      const std::string info = describe_file(path_, asf_);
      EXPECT_FALSE(info.empty()) << how;
    } catch (const std::exception& e) {
      ADD_FAILURE() << path_.filename() << " " << how << ": reads, but describe_file throws "
                    << e.what();
    }
    return true;
  }

  // Every cut in [0, dense) with the given step, and `sparse` random cuts beyond; `must_reject`
  // says which lengths a reader must refuse (a file cut before the end of its data).
  void truncations(const std::string& good, std::size_t dense, std::size_t step, std::size_t sparse,
                   unsigned seed, const std::function<bool(std::size_t)>& must_reject = {}) {
    std::vector<std::size_t> cuts;
    for (std::size_t n = 0; n < std::min(good.size(), dense); n += step) cuts.push_back(n);
    Random random(seed);
    for (std::size_t i = 0; i < sparse; ++i) cuts.push_back(random.below(good.size()));
    for (std::size_t n : cuts) {
      const bool read = attempt(good.substr(0, n), "truncated to " + std::to_string(n) + " bytes");
      if (must_reject && must_reject(n)) {
        EXPECT_FALSE(read) << path_.filename() << " truncated to " << n << " of " << good.size()
                           << " bytes was read";
      }
    }
  }

  // `trials` copies with 1 to 4 bits flipped, three quarters of them within the first `front`
  // bytes (headers and parameters, where a flip changes most).
  void bit_flips(const std::string& good, int trials, unsigned seed, std::size_t front) {
    Random random(seed);
    front = std::min(front, good.size());
    for (int t = 0; t < trials; ++t) {
      std::string damaged = good;
      std::string how = "seed " + std::to_string(seed) + " trial " + std::to_string(t) + ": flips";
      const std::size_t flips = 1 + random.below(4);
      for (std::size_t k = 0; k < flips; ++k) {
        const std::size_t at = random.below(4) ? random.below(front) : random.below(good.size());
        const auto mask = static_cast<char>(1u << random.below(8));
        damaged[at] = static_cast<char>(damaged[at] ^ mask);
        how += " " + std::to_string(at) + "^" + std::to_string(static_cast<unsigned char>(mask));
      }
      attempt(damaged, how);
    }
  }

  // Bytes deleted or inserted, which shift every offset after them.
  void shifts(const std::string& good, int trials, unsigned seed, std::size_t front) {
    Random random(seed);
    front = std::min(front, good.size());
    for (int t = 0; t < trials; ++t) {
      std::string damaged = good;
      const std::size_t at = random.below(front);
      const std::size_t n = 1 + random.below(3);
      std::string how = "seed " + std::to_string(seed) + " trial " + std::to_string(t) + ": ";
      if (random.below(2)) {
        damaged.erase(at, n);
        how += std::to_string(n) + " bytes deleted at " + std::to_string(at);
      } else {
        const auto byte = static_cast<char>(random.below(256));
        damaged.insert(at, n, byte);
        how += std::to_string(n) + " bytes " + std::to_string(static_cast<unsigned char>(byte)) +
               " inserted at " + std::to_string(at);
      }
      attempt(damaged, how);
    }
  }

  // Lines deleted, repeated, swapped with the next, or joined to the next: damage that keeps
  // every line well formed, which bit flips rarely make.
  void line_edits(const std::string& good, int trials, unsigned seed) {
    std::vector<std::string> lines;
    std::istringstream in(good);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    ASSERT_GE(lines.size(), 2u);
    Random random(seed);
    for (int t = 0; t < trials; ++t) {
      std::vector<std::string> damaged = lines;
      const std::size_t at = random.below(lines.size() - 1);
      const std::size_t kind = random.below(4);
      switch (kind) {
        case 0:
          damaged.erase(damaged.begin() + static_cast<std::ptrdiff_t>(at));
          break;
        case 1:
          damaged.insert(damaged.begin() + static_cast<std::ptrdiff_t>(at), damaged[at]);
          break;
        case 2:
          std::swap(damaged[at], damaged[at + 1]);
          break;
        default:
          damaged[at] += " " + damaged[at + 1];
          damaged.erase(damaged.begin() + static_cast<std::ptrdiff_t>(at + 1));
          break;
      }
      std::string text;
      for (const std::string& line : damaged) text += line + "\n";
      attempt(text, "seed " + std::to_string(seed) + " trial " + std::to_string(t) +
                        ": line edit " + std::to_string(kind) + " at line " +
                        std::to_string(at + 1));
    }
  }

  int read_count() const { return read_count_; }
  int rejected() const { return rejected_; }

 private:
  std::filesystem::path path_;
  Read read_;
  std::filesystem::path asf_;
  int read_count_ = 0, rejected_ = 0;
};

// Both outcomes occur: the damage is caught, and harmless damage (a digit changed) still reads.
// Without this a fuzz run that rejected everything, say for a wrong path, would pass.
void expect_both_outcomes(const Fuzzer& fuzzer, const std::string& what) {
  EXPECT_GT(fuzzer.read_count(), 0) << what << ": nothing read";
  EXPECT_GT(fuzzer.rejected(), 0) << what << ": nothing rejected";
}

std::string with_crlf(const std::string& text) {
  std::string out;
  for (char c : text) out += c == '\n' ? std::string("\r\n") : std::string(1, c);
  return out;
}

// ---------------------------------------------------------------------------------------------
// What a successful read must deliver: a result the rest of the program can index safely.

void check_trial(const MarkerTrial& t) {
  if (t.names.size() != t.labels.size() && !t.labels.empty())
    throw std::logic_error("labels and names differ in number");
  if (t.frames.size() != t.valid.size()) throw std::logic_error("frames and validity differ");
  if (!(t.frame_rate >= 0.0) || !std::isfinite(t.frame_rate))
    throw std::logic_error("bad frame rate");
  for (std::size_t f = 0; f < t.num_frames(); ++f) {
    if (t.frames[f].cols() != static_cast<Eigen::Index>(t.num_markers()) ||
        t.valid[f].size() != t.num_markers())
      throw std::logic_error("frame " + std::to_string(f) + " has the wrong number of markers");
    for (std::size_t m = 0; m < t.num_markers(); ++m)
      if (t.valid[f][m] && !t.frames[f].col(static_cast<Eigen::Index>(m)).allFinite())
        throw std::logic_error("a valid sample is not finite");
  }
  if (t.num_frames() > 0) t.frame(t.num_frames() - 1);
}

void check_mesh(const TriMesh& mesh) {
  if (mesh.num_vertices() == 0 || mesh.num_faces() == 0) throw std::logic_error("empty mesh");
  if (!mesh.V.allFinite()) throw std::logic_error("non-finite vertex");
  if (mesh.F.minCoeff() < 0 || mesh.F.maxCoeff() >= mesh.num_vertices())
    throw std::logic_error("face index out of range");
  if (!mesh.group_of_face.empty() &&
      mesh.group_of_face.size() != static_cast<std::size_t>(mesh.num_faces()))
    throw std::logic_error("group_of_face has the wrong size");
  for (int g : mesh.group_of_face)
    if (g < 0 || static_cast<std::size_t>(g) >= mesh.group_names.size())
      throw std::logic_error("group index out of range");
  vertex_normals(mesh);
}

// Turns a pgm::Error thrown by a check after a successful read into a test failure, so that it
// is not counted as the reader rejecting the file.
template <class F>
void must_not_throw(F&& f, const char* what) {
  try {
    f();
  } catch (const pgm::Error& e) {
    throw std::logic_error(std::string(what) + " throws '" + e.what() +
                           "' on what the reader returned");
  }
}

void read_markers_checked(const std::filesystem::path& path) {
  const MarkerTrial trial = read_markers(path);
  must_not_throw([&] { check_trial(trial); }, "the trial check");
}

void read_mesh_checked(const std::filesystem::path& path) {
  // Metres: fixed units, so the test meshes of any size read (Auto is tested elsewhere).
  const TriMesh mesh = read_mesh(path, MeshReadOptions{LengthUnit::Metre});
  must_not_throw([&] { check_mesh(mesh); }, "the mesh check");
}

void read_asf_checked(const std::filesystem::path& path) {
  const Skeleton s = read_asf(path);
  for (std::size_t b = 1; b < s.bones.size(); ++b)
    if (s.bones[b].parent < 0 || s.bones[b].parent >= static_cast<int>(b))
      throw std::logic_error("a bone's parent does not come before it");
  must_not_throw([&] { rest_pose(s); }, "rest_pose");
}

// The inputs are built here rather than from synth::make_body, which takes seconds under
// AddressSanitizer.

// The 41 CMU markers at random places about a person's size, some samples missing.
MarkerTrial cmu_trial(std::size_t frames, unsigned seed) {
  Random random(seed);
  const auto coordinate = [&] { return static_cast<double>(random.below(2001)) / 1000.0 - 1.0; };
  MarkerTrial trial;
  trial.names = synth::cmu41_marker_names();
  for (const std::string& name : trial.names) trial.labels.push_back("fuzz:" + name);
  trial.frame_rate = 120.0;
  trial.first_frame = 40;
  const auto markers = static_cast<Eigen::Index>(trial.names.size());
  for (std::size_t f = 0; f < frames; ++f) {
    Eigen::Matrix3Xd positions(3, markers);
    for (Eigen::Index m = 0; m < markers; ++m)
      positions.col(m) << coordinate(), coordinate(), 1.0 + coordinate();
    trial.frames.push_back(positions);
    std::vector<std::uint8_t> valid(trial.names.size(), 1);
    for (std::size_t m = f; m < valid.size(); m += 7) valid[m] = 0;
    trial.valid.push_back(valid);
  }
  return trial;
}

// A small skeleton of every kind of bone: rotations only, none, translations and length, turned
// axes; CMU's units.
Skeleton code_skeleton() {
  Skeleton s;
  s.name = "code built";
  s.metres_per_unit = 0.0254 / 0.45;
  s.root_order = {Dof::TX, Dof::TY, Dof::TZ, Dof::RX, Dof::RY, Dof::RZ};
  s.root_position = Eigen::Vector3d(0, 1, 0);
  s.bones.emplace_back();
  s.bones[0].name = "root";
  s.bones[0].dofs = s.root_order;
  const struct {
    const char* name;
    int parent;
    Eigen::Vector3d direction;
    double length;
    double turn;  // degrees about z of the bone's axis
    std::vector<Dof> dofs;
  } bones[] = {
      {"lhip", 0, {1, -1, 0}, 0.1, 0, {}},
      {"lfemur", 1, {0, -1, 0}, 0.4, 20, {Dof::RX, Dof::RY, Dof::RZ}},
      {"ltibia", 2, {0, -1, 0}, 0.4, 0, {Dof::RX}},
      {"rhip", 0, {-1, -1, 0}, 0.1, 0, {}},
      {"rfemur", 4, {0, -1, 0}, 0.4, -20, {Dof::RX, Dof::RY, Dof::RZ}},
      {"spine", 0, {0, 1, 0}, 0.3, 0, {Dof::RX, Dof::RZ}},
      {"neck", 6, {0, 1, 0.1}, 0.1, 0, {Dof::TX, Dof::TY, Dof::TZ, Dof::L}},
      {"larm", 6, {1, 0, 0}, 0.3, -90, {Dof::RZ, Dof::RY}},
  };
  for (const auto& b : bones) {
    Bone bone;
    bone.name = b.name;
    bone.parent = b.parent;
    bone.direction = b.direction.normalized();
    bone.length = b.length;
    bone.axis = Eigen::AngleAxisd(b.turn * EIGEN_PI / 180.0, Eigen::Vector3d::UnitZ()).matrix();
    bone.dofs = b.dofs;
    s.bones.push_back(bone);
  }
  return s;
}

// `frames` frames of made-up values for every dof.
Motion code_motion(const Skeleton& s, int frames) {
  Motion motion;
  for (int f = 0; f < frames; ++f) {
    MotionFrame frame(s.bones.size());
    for (std::size_t b = 0; b < s.bones.size(); ++b) {
      const std::size_t n = b == 0 ? s.root_order.size() : s.bones[b].dofs.size();
      for (std::size_t k = 0; k < n; ++k)
        frame[b].push_back(0.5 * static_cast<double>(f + 1) - 0.25 * static_cast<double>(b + k));
    }
    motion.frames.push_back(frame);
  }
  return motion;
}

// An n x n grid of vertices in the xy plane, 2 m tall, its triangles in two groups.
TriMesh grid_mesh(int n) {
  TriMesh mesh;
  mesh.V.resize(n * n, 3);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      mesh.V.row(i * n + j) << 2.0 * j / (n - 1), 2.0 * i / (n - 1), 0.01 * ((i * j) % 5);
  mesh.F.resize(2 * (n - 1) * (n - 1), 3);
  mesh.group_names = {"lower", "upper"};
  Eigen::Index f = 0;
  for (int i = 0; i + 1 < n; ++i)
    for (int j = 0; j + 1 < n; ++j) {
      const int v = i * n + j;
      mesh.F.row(f++) << v, v + 1, v + n + 1;
      mesh.F.row(f++) << v, v + n + 1, v + n;
      mesh.group_of_face.insert(mesh.group_of_face.end(), 2, i < n / 2 ? 0 : 1);
    }
  return mesh;
}

class Fuzz : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test_support::temp_dir(std::string("fuzz-") +
                                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override {
    if (!HasFailure()) std::filesystem::remove_all(dir_);  // kept for a look after a failure
  }
  std::filesystem::path dir_;
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// Markers

TEST_F(Fuzz, C3DInEveryProcessorAndStorage) {
  const MarkerTrial trial = cmu_trial(6, 1);
  struct Format {
    C3DStorage storage;
    C3DProcessor processor;
  };
  unsigned seed = 100;
  for (const Format format : {Format{C3DStorage::Float, C3DProcessor::Intel},
                              Format{C3DStorage::Integer, C3DProcessor::DEC},
                              Format{C3DStorage::Float, C3DProcessor::MIPS}}) {
    write_c3d(dir_ / "good.c3d", trial, {format.storage, format.processor, "mm"});
    const std::string good = read_bytes(dir_ / "good.c3d");
    // Where the point data ends: the header's word 9 is its first 512-byte block.
    const auto b = [&](std::size_t i) {
      return static_cast<std::size_t>(static_cast<unsigned char>(good[i]));
    };
    const std::size_t start_block =
        format.processor == C3DProcessor::MIPS ? b(16) << 8 | b(17) : b(16) | b(17) << 8;
    const std::size_t sample = format.storage == C3DStorage::Float ? 16 : 8;
    const std::size_t data_end =
        (start_block - 1) * 512 + trial.num_frames() * trial.num_markers() * sample;
    ASSERT_LE(data_end, good.size());

    Fuzzer fuzzer(dir_, "f.c3d", read_markers_checked);
    ASSERT_TRUE(fuzzer.attempt(good, "undamaged"));
    fuzzer.truncations(good, 2048, 5, 60, seed++, [&](std::size_t n) { return n < data_end; });
    fuzzer.bit_flips(good, 400, seed++, 2048);
    fuzzer.shifts(good, 100, seed++, 2048);
    expect_both_outcomes(fuzzer, "C3D");
  }
}

namespace {
const char* const kTrc =
    "PathFileType\t4\t(X/Y/Z)\tfuzz.trc\n"
    "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\n"
    "100\t100\t5\t3\tcm\t100\n"
    "Frame#\tTime\tS:LFHD\t\t\tS:CLAV\t\t\tRTOE\n"
    "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\tX3\tY3\tZ3\n"
    "\n"
    "1\t0.00\t10.5\t-2.25\t160.0\t0.5\t1.5\t140.25\t1e1\t2E-1\t3\n"
    "2\t0.01\t\t\t\t0.5\t1.5\t140.25\t10\t0.2\t3\n"
    "3\t0.02\t10.5\t-2.25\t160.0\tNaN\tNaN\tNaN\t10\t0.2\t3\n"
    "4\t0.03\t10.5\t-2.25\t160.0\t0\t0\t0\n"
    "5\t0.04\t10.5\t-2.25\t160.0\t0.5\t1.5\t140.25\t10\t0.2\t3\n";

const char* const kCsv =
    "# units: mm\n"
    "# rate = 120\n"
    "frame,time,LFHD_x,LFHD_y,LFHD_z,CLAV.x,CLAV.y,CLAV.z\n"
    "1,0.0,101.5,20.1,1600.2,1.0,2.0,1400\n"
    "2,0.00833,,,,1.0,2.0,1400\n"
    "3,0.01667,101.5,20.1,1600.2,nan,nan,nan\n"
    "4,0.025,101.5,20.1,1600.2,1.0,2.0,1400\n";

const char* const kCsvSpanning =
    "frame,LFHD,,,RFHD,RFHD,RFHD\n"
    ",x,y,z,x,y,z\n"
    "10,1,2,3,4,5,6\n"
    "11,1,2,3,,,\n";
}  // namespace

TEST_F(Fuzz, TrcAndCsv) {
  unsigned seed = 200;
  const std::vector<std::pair<std::string, std::string>> files = {{"f.trc", kTrc},
                                                                  {"crlf.trc", with_crlf(kTrc)},
                                                                  {"f.csv", kCsv},
                                                                  {"spanning.csv", kCsvSpanning}};
  for (const auto& [name, text] : files) {
    Fuzzer fuzzer(dir_, name, read_markers_checked);
    ASSERT_TRUE(fuzzer.attempt(text, "undamaged")) << name;
    fuzzer.truncations(text, text.size(), 1, 0, seed++);
    fuzzer.bit_flips(text, 300, seed++, text.size());
    fuzzer.shifts(text, 60, seed++, text.size());
    fuzzer.line_edits(text, 100, seed++);
    expect_both_outcomes(fuzzer, name);
  }
}

// ---------------------------------------------------------------------------------------------
// Skeletons and motion

namespace {
// Features write_asf does not produce: a :documentation section, limits over several lines (with
// inf), radians, another axis order, comments, tabs, ids and masses.
const char* const kRichAsf =
    "# a hand-written skeleton\n"
    ":version 1.10\n"
    ":name rich one\n"
    ":units\n"
    "  mass 1.0\n"
    "  length 0.45\n"
    "  angle rad\n"
    ":documentation\n"
    "   free text: begin end :root (1 2)\n"
    ":root\n"
    "  order TX TY TZ RZ RY RX\n"
    "  axis ZYX\n"
    "  position 0 1.5 0\n"
    "  orientation 0 0.1 0\n"
    ":bonedata\n"
    "  begin\n"
    "    id 1\n"
    "    name\tspine\n"
    "    direction 0 1 0\n"
    "    length 4.5\n"
    "    axis 0 0 0.5 XYZ\n"
    "    dof rx ry rz\n"
    "    limits (-1.0 1.0)\n"
    "           (-inf inf)\n"
    "           (-0.5, 0.5)\n"
    "    bodymass 2\n"
    "    cofmass 1\n"
    "  end\n"
    "  begin\n"
    "    id 2\n"
    "    name arm # comment after a value\n"
    "    direction 1 0 0\n"
    "    length 2.25\n"
    "    axis 0.1 0.2 0.3 ZXY\n"
    "    dof rz tx l\n"
    "    limits (-3 3) (0 1) (-1 1)\n"
    "  end\n"
    "  begin\n"
    "    name tip\n"
    "    direction 0 0 -2\n"
    "    length 0\n"
    "    axis 0 0 0 XYZ\n"
    "  end\n"
    ":hierarchy\n"
    "  begin\n"
    "    root spine\n"
    "    spine arm\n"
    "    arm tip\n"
    "  end\n";

// The length up to which a cut ASF must be refused: anything short of the hierarchy's final
// `end` is an incomplete skeleton (the hierarchy is the last section in both files used here).
std::size_t asf_complete_length(const std::string& text) {
  const std::size_t end = text.rfind("end");
  EXPECT_NE(end, std::string::npos);
  EXPECT_NE(text.rfind(":hierarchy"), std::string::npos);
  EXPECT_LT(text.rfind(":hierarchy"), end) << "the hierarchy must be the last section";
  return end + 3;
}
}  // namespace

TEST_F(Fuzz, AsfWrittenAndHandWritten) {
  write_asf(dir_ / "written.asf", code_skeleton());
  const std::string written = read_bytes(dir_ / "written.asf");
  unsigned seed = 300;
  const std::vector<std::pair<std::string, std::string>> files = {
      {"written.asf", written}, {"rich.asf", kRichAsf}, {"crlf.asf", with_crlf(kRichAsf)}};
  for (const auto& [name, text] : files) {
    Fuzzer fuzzer(dir_, "f-" + name, read_asf_checked);
    ASSERT_TRUE(fuzzer.attempt(text, "undamaged")) << name;
    const std::size_t complete = asf_complete_length(text);
    fuzzer.truncations(text, text.size(), 1 + text.size() / 300, 0, seed++,
                       [&](std::size_t n) { return n < complete; });
    fuzzer.bit_flips(text, 400, seed++, text.size());
    fuzzer.shifts(text, 80, seed++, text.size());
    fuzzer.line_edits(text, 150, seed++);
    expect_both_outcomes(fuzzer, name);
  }
}

TEST_F(Fuzz, AmcWrittenWithItsSkeleton) {
  const Skeleton skeleton = code_skeleton();
  write_asf(dir_ / "s.asf", skeleton);
  write_amc(dir_ / "written.amc", skeleton, code_motion(skeleton, 3));
  const std::string written = read_bytes(dir_ / "written.amc");
  // The hand-written skeleton's motion in radians, with comments and CRLF line ends.
  write_bytes(dir_ / "rich.asf", kRichAsf);
  const std::string rich = with_crlf(
      "# motion\n:FULLY-SPECIFIED\n:RADIANS\n1\nroot 0 1 2 0.1 0.2 0.3\n"
      "spine 0.1 -0.2 0.3\narm 0.5 0.01 0.2 # comment\n2\nroot 0 1 2.5 0 0 0\n"
      "arm -0.5 0 0\n3\nspine 1e-3 2E-2 -0\n");
  const Skeleton read_skeleton = read_asf(dir_ / "s.asf");
  const Skeleton rich_skeleton = read_asf(dir_ / "rich.asf");
  unsigned seed = 400;
  struct Case {
    std::string name, text;
    const Skeleton* skeleton;
    std::filesystem::path asf;
  };
  for (const Case& c : {Case{"written.amc", written, &read_skeleton, dir_ / "s.asf"},
                        Case{"rich.amc", rich, &rich_skeleton, dir_ / "rich.asf"}}) {
    const Skeleton& s = *c.skeleton;
    Fuzzer fuzzer(
        dir_, "f-" + c.name,
        [&s](const std::filesystem::path& path) {
          const Motion m = read_amc(path, s);
          must_not_throw(
              [&] {
                for (const MotionFrame& frame : m.frames) forward_kinematics(s, frame);
              },
              "forward_kinematics");
        },
        c.asf);
    ASSERT_TRUE(fuzzer.attempt(c.text, "undamaged")) << c.name;
    fuzzer.truncations(c.text, c.text.size(), 1 + c.text.size() / 300, 0, seed++);
    fuzzer.bit_flips(c.text, 400, seed++, c.text.size());
    fuzzer.shifts(c.text, 80, seed++, c.text.size());
    fuzzer.line_edits(c.text, 150, seed++);
    expect_both_outcomes(fuzzer, c.name);
  }
}

// ---------------------------------------------------------------------------------------------
// Meshes

namespace {
// OBJ features write_obj does not produce: texture and normal references, relative indices,
// polygons, `o`, smoothing, materials, lines and points, a continued line.
const char* const kRichObj =
    "# hand-written\nmtllib absent.mtl\no first\nv 0 0 0\nv 1.5 0 0 1.0\nv 1 1 -2e-1\n"
    "v 0 1 0\nv 0.5 0.5 1\nvt 0 0\nvt 1 1 0\nvn 0 0 1\nvp 0.5\ng a b\nusemtl skin\n"
    "f 1/1/1 2/2/1 3/1/1 4/2/1\ns off\nf -1 -2 -3\ng c\ns 1\nf 2//1 3//1 5//1\n"
    "f 1/2 4/1 5/2\nl 1 2\np 3\no second\nf 5 4 3 2 1\n";
}  // namespace

TEST_F(Fuzz, ObjWrittenAndHandWritten) {
  // A small written mesh with groups (an octahedron), and a larger one.
  TriMesh octahedron;
  octahedron.V.resize(6, 3);
  octahedron.V << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
  octahedron.F.resize(8, 3);
  octahedron.F << 0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5;
  octahedron.group_names = {"top", "bottom"};
  octahedron.group_of_face = {0, 0, 0, 0, 1, 1, 1, 1};
  write_obj(dir_ / "octahedron.obj", octahedron, LengthUnit::Centimetre);
  write_obj(dir_ / "grid.obj", grid_mesh(20), LengthUnit::Millimetre);
  const std::string small = read_bytes(dir_ / "octahedron.obj");
  const std::string large = read_bytes(dir_ / "grid.obj");

  unsigned seed = 500;
  for (const auto& [name, text] : std::vector<std::pair<std::string, std::string>>{
           {"octahedron.obj", small}, {"rich.obj", kRichObj}, {"crlf.obj", with_crlf(kRichObj)}}) {
    Fuzzer fuzzer(dir_, "f-" + name, read_mesh_checked);
    ASSERT_TRUE(fuzzer.attempt(text, "undamaged")) << name;
    fuzzer.truncations(text, text.size(), 1, 0, seed++);
    fuzzer.bit_flips(text, 400, seed++, text.size());
    fuzzer.shifts(text, 80, seed++, text.size());
    fuzzer.line_edits(text, 150, seed++);
    expect_both_outcomes(fuzzer, name);
  }
  // The grid is larger (about 20 kB): fewer, sparser attempts.
  Fuzzer fuzzer(dir_, "f-grid.obj", read_mesh_checked);
  ASSERT_TRUE(fuzzer.attempt(large, "undamaged"));
  fuzzer.truncations(large, 0, 1, 30, seed++);
  fuzzer.bit_flips(large, 40, seed++, large.size());
  fuzzer.line_edits(large, 20, seed++);
  expect_both_outcomes(fuzzer, "grid.obj");
}

namespace {
// A binary PLY of a square pyramid with every property type and several list count types.
std::string binary_ply(bool big_endian) {
  std::string out = std::string("ply\nformat ") +
                    (big_endian ? "binary_big_endian" : "binary_little_endian") +
                    " 1.0\ncomment every type\nobj_info x\n"
                    "element vertex 5\nproperty double x\nproperty float y\nproperty int z\n"
                    "property uchar red\nproperty char c\nproperty ushort us\nproperty short s\n"
                    "property uint ui\nproperty list ushort float extra\n"
                    "element face 2\nproperty list uchar int vertex_indices\n"
                    "element other 1\nproperty list int uchar bytes\nend_header\n";
  const auto put = [&](const auto value) {
    char raw[sizeof value];
    std::memcpy(raw, &value, sizeof value);
    const bool swap = big_endian == (std::endian::native == std::endian::little);
    if (swap) std::reverse(raw, raw + sizeof value);
    out.append(raw, sizeof value);
  };
  const double xs[5] = {0, 1, 1, 0, 0.5};
  const float ys[5] = {0, 0, 1, 1, 0.5f};
  for (int v = 0; v < 5; ++v) {
    put(xs[v]);
    put(ys[v]);
    put(static_cast<std::int32_t>(v == 4 ? 1 : 0));
    put(static_cast<std::uint8_t>(200));
    put(static_cast<std::int8_t>(-3));
    put(static_cast<std::uint16_t>(60000));
    put(static_cast<std::int16_t>(-2));
    put(static_cast<std::uint32_t>(7));
    put(static_cast<std::uint16_t>(v % 3));
    for (int k = 0; k < v % 3; ++k) put(0.25f);
  }
  put(static_cast<std::uint8_t>(4));
  for (const std::int32_t i : {0, 1, 2, 3}) put(i);
  put(static_cast<std::uint8_t>(3));
  for (const std::int32_t i : {0, 1, 4}) put(i);
  put(static_cast<std::int32_t>(2));
  put(static_cast<std::uint8_t>(9));
  put(static_cast<std::uint8_t>(8));
  return out;
}
}  // namespace

TEST_F(Fuzz, PlyWrittenAndBinary) {
  // write_ply's ASCII output: the mesh plus coloured points.
  TriMesh pyramid;
  pyramid.V.resize(5, 3);
  pyramid.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0.5, 0.5, 1;
  pyramid.F.resize(6, 3);
  pyramid.F << 0, 2, 1, 0, 3, 2, 0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4;
  write_ply(dir_ / "written.ply", pyramid,
            {{Eigen::Vector3d(0.5, 0.5, 0.5), {255, 0, 0}}, {Eigen::Vector3d(2, 2, 2), {0, 9, 0}}},
            LengthUnit::Millimetre);
  const std::string ascii = read_bytes(dir_ / "written.ply");
  unsigned seed = 600;
  for (const auto& [name, text, binary] : std::vector<std::tuple<std::string, std::string, bool>>{
           {"written.ply", ascii, false},
           {"little.ply", binary_ply(false), true},
           {"big.ply", binary_ply(true), true}}) {
    const std::size_t header = text.find("end_header") + 11;
    Fuzzer fuzzer(dir_, "f-" + name, read_mesh_checked);
    ASSERT_TRUE(fuzzer.attempt(text, "undamaged")) << name;
    // A binary PLY cut anywhere lacks bytes its header promises.
    fuzzer.truncations(text, text.size(), 1, 0, seed++,
                       // Copies: clang 14 cannot capture structured bindings.
                       [binary = binary, size = text.size(), header](std::size_t n) {
                         return binary ? n < size : n < header;
                       });
    fuzzer.bit_flips(text, 500, seed++, binary ? header : text.size());
    fuzzer.shifts(text, 100, seed++, text.size());
    if (!binary) fuzzer.line_edits(text, 150, seed++);
    expect_both_outcomes(fuzzer, name);
  }
}

// Found by fuzz_truth_json: a float far outside int where an integer belongs made nlohmann's
// conversion undefined behaviour (UBSan); it must be a ParseError naming the file.
TEST(TruthFile, NonIntegerPartIndicesAreParseErrors) {
  const auto dir = test_support::temp_dir("truth-file");
  for (const std::string part : {"5.55556e+122", "1.5", "-1", "1", "\"a\""}) {
    const auto path = dir / "truth.json";
    std::ofstream(path) << R"({"markers": {"CLAV": 0}, "parts": ["trunk"], "vertex_part": [0, )"
                        << part << "]}";
    EXPECT_THROW(registration::read_truth(path), pgm::ParseError) << part;
  }
  std::ofstream(dir / "good.json")
      << R"({"markers": {"CLAV": 0}, "parts": ["trunk"], "vertex_part": [0, 0]})";
  EXPECT_EQ(registration::read_truth(dir / "good.json").vertex_part.size(), 2u);
}
