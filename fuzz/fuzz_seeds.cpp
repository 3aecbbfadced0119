// Writes the fuzz targets' seed corpora: SEEDS_DIR/<target>/..., from the project's own generated
// files (a small demo body, its trial, skeleton and motion, small models written by pgm's
// writers), never from shared data. Seeds are kept to a few KB: libFuzzer mutates small inputs
// best. Usage: fuzz_seeds SEEDS_DIR SOURCE_DIR
//
// The build runs it (fuzz/CMakeLists.txt); the targets take each directory as a read-only corpus.

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "pgm/error.hpp"
#include "pgm/evidence.hpp"
#include "pgm/infer/solve.hpp"
#include "pgm/io/libdai_fg.hpp"
#include "pgm/io/samples_csv.hpp"
#include "pgm/io/uai.hpp"
#include "registration/markers.hpp"
#include "registration/mesh.hpp"
#include "registration/result_io.hpp"
#include "registration/skeleton.hpp"
#include "registration/synth.hpp"

namespace fs = std::filesystem;
using namespace registration;

namespace {

void put(const fs::path& dir, const std::string& name, const std::string& bytes) {
  fs::create_directories(dir);
  std::ofstream out(dir / name, std::ios::binary);
  out << bytes;
  if (!out) throw pgm::Error((dir / name).string() + ": cannot write");
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw pgm::Error(path.string() + ": cannot read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The first `faces` triangles of `mesh` and the vertices they use, renumbered in order of use:
// a piece of the body small enough for a seed, in two groups.
TriMesh piece_of(const TriMesh& mesh, int faces) {
  std::map<int, int> renumber;
  TriMesh piece;
  piece.F.resize(faces, 3);
  for (int f = 0; f < faces; ++f)
    for (int k = 0; k < 3; ++k)
      piece.F(f, k) = renumber.try_emplace(mesh.F(f, k), int(renumber.size())).first->second;
  piece.V.resize(Eigen::Index(renumber.size()), 3);
  for (const auto& [old_id, new_id] : renumber) piece.V.row(new_id) = mesh.V.row(old_id);
  piece.group_names = {"body", "skin"};
  for (int f = 0; f < faces; ++f) piece.group_of_face.push_back(f < faces / 2 ? 0 : 1);
  return piece;
}

template <class T>
void append(std::string& bytes, T value, bool big_endian) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  if (big_endian)
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(raw[i], raw[sizeof(T) - 1 - i]);
  bytes.append(raw, sizeof(T));
}

// A binary PLY as other tools write them: float vertices with a normal-less extra property, and
// uchar-counted int index lists.
std::string binary_ply(const TriMesh& mesh, bool big_endian) {
  std::string bytes =
      "ply\nformat binary_" + std::string(big_endian ? "big" : "little") + "_endian 1.0\n" +
      "comment fuzz seed\nelement vertex " + std::to_string(mesh.num_vertices()) +
      "\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar quality\nelement face " +
      std::to_string(mesh.num_faces()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  for (Eigen::Index v = 0; v < mesh.num_vertices(); ++v) {
    for (int k = 0; k < 3; ++k) append(bytes, static_cast<float>(mesh.V(v, k)), big_endian);
    append(bytes, std::uint8_t{7}, big_endian);
  }
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    append(bytes, std::uint8_t{3}, big_endian);
    for (int k = 0; k < 3; ++k) append(bytes, static_cast<std::int32_t>(mesh.F(f, k)), big_endian);
  }
  return bytes;
}

std::string ascii_stl(const TriMesh& mesh) {
  std::ostringstream s;
  s << "solid piece\n";
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    s << " facet normal 0 0 1\n  outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const auto v = mesh.V.row(mesh.F(f, k));
      s << "   vertex " << v(0) << ' ' << v(1) << ' ' << v(2) << '\n';
    }
    s << "  endloop\n endfacet\n";
  }
  s << "endsolid piece\n";
  return s.str();
}

std::string binary_stl(const TriMesh& mesh) {
  std::string bytes(80, ' ');
  append(bytes, static_cast<std::uint32_t>(mesh.num_faces()), false);
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) append(bytes, 0.0f, false);
    for (int k = 0; k < 3; ++k)
      for (int axis = 0; axis < 3; ++axis)
        append(bytes, static_cast<float>(mesh.V(mesh.F(f, k), axis)), false);
    append(bytes, std::uint16_t{0}, false);
  }
  return bytes;
}

// TRC and CSV of the first `markers` markers of a trial, in millimetres, as marker_text reads
// them (one sample missing, to have a gap).
std::string trc_of(const MarkerTrial& trial, std::size_t markers) {
  std::ostringstream s;
  s << "PathFileType\t4\t(X/Y/Z)\tseed.trc\n"
       "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\n"
    << trial.frame_rate << '\t' << trial.frame_rate << '\t' << trial.num_frames() << '\t' << markers
    << "\tmm\t" << trial.frame_rate << "\nFrame#\tTime";
  for (std::size_t m = 0; m < markers; ++m) s << '\t' << trial.labels[m] << "\t\t";
  s << "\n\t";
  for (std::size_t m = 0; m < markers; ++m) s << "\tX" << m + 1 << "\tY" << m + 1 << "\tZ" << m + 1;
  s << "\n\n";
  for (std::size_t f = 0; f < trial.num_frames(); ++f) {
    s << f + 1 << '\t' << double(f) / trial.frame_rate;
    for (std::size_t m = 0; m < markers; ++m) {
      const bool gap = f == 1 && m == 1;
      for (int k = 0; k < 3; ++k) {
        s << '\t';
        if (!gap) s << trial.frames[f](k, Eigen::Index(m)) * 1000.0;
      }
    }
    s << '\n';
  }
  return s.str();
}

std::string csv_of(const MarkerTrial& trial, std::size_t markers) {
  std::ostringstream s;
  s << "# units: mm\n# rate = " << trial.frame_rate << "\nframe,time";
  for (std::size_t m = 0; m < markers; ++m)
    s << ',' << trial.names[m] << "_x," << trial.names[m] << "_y," << trial.names[m] << "_z";
  s << '\n';
  for (std::size_t f = 0; f < trial.num_frames(); ++f) {
    s << f + 1 << ',' << double(f) / trial.frame_rate;
    for (std::size_t m = 0; m < markers; ++m)
      for (int k = 0; k < 3; ++k) {
        s << ',';
        if (!(f == 1 && m == 1)) s << trial.frames[f](k, Eigen::Index(m)) * 1000.0;
      }
    s << '\n';
  }
  return s.str();
}

// The first `frames` frames and `markers` markers of a trial.
MarkerTrial cut(const MarkerTrial& trial, std::size_t frames, std::size_t markers) {
  MarkerTrial out = trial;
  out.labels.resize(markers);
  out.names.resize(markers);
  out.frames.resize(frames);
  out.valid.resize(frames);
  for (std::size_t f = 0; f < frames; ++f) {
    out.frames[f] = trial.frames[f].leftCols(Eigen::Index(markers));
    out.valid[f].resize(markers);
  }
  return out;
}

// Small models with tables that are not all alike, for the UAI and .fg targets.
// Small models with tables that are not all alike, for the UAI and .fg targets: the evidence
// model's chain, and optionally a factor over three variables (with zeros) and a constant.
pgm::FactorGraph small_model(bool with_triple) {
  const pgm::FactorGraph chain = fuzz_support::evidence_model();
  pgm::FactorGraph graph(chain.cards());
  int k = 0;
  for (const pgm::TableFactor& f : chain.factors()) {
    std::vector<double> log_values(f.size());
    for (double& lv : log_values) lv = std::log(0.25 + 0.5 * ((k++ * 7) % 5));
    graph.add_factor(pgm::TableFactor(f.scope(), std::move(log_values)));
  }
  if (with_triple) {
    std::vector<double> log_values(2 * 3 * 5);
    for (std::size_t i = 0; i < log_values.size(); ++i)
      log_values[i] = i % 4 ? std::log(double(i)) : -INFINITY;
    graph.add_factor(pgm::TableFactor(pgm::VarSet{graph.var(0), graph.var(1), graph.var(3)},
                                      std::move(log_values)));
    graph.add_factor(pgm::TableFactor());  // a constant
  }
  return graph;
}

template <class Write>
std::string written(Write&& write) {
  std::ostringstream s;
  write(s);
  return s.str();
}

void write_model_seeds(const fs::path& out, const fs::path& source) {
  for (const bool triple : {false, true}) {
    const pgm::FactorGraph graph = small_model(triple);
    const std::string name = triple ? "triple" : "chain";
    put(out / "fuzz_uai_model", name + ".uai",
        written([&](std::ostream& s) { pgm::write_uai_model(s, graph); }));
    put(out / "fuzz_uai_model", name + "-bayes.uai",
        written([&](std::ostream& s) { pgm::write_uai_model(s, graph, "BAYES"); }));
    put(out / "fuzz_libdai_fg", name + ".fg",
        written([&](std::ostream& s) { pgm::write_libdai_fg(s, graph); }));
  }
  // A Bayesian network, each child listed last (not in id order).
  put(out / "fuzz_uai_model", "sprinkler-bayes.uai",
      slurp(source / "data" / "demo" / "sprinkler.uai"));
  const pgm::FactorGraph graph = small_model(false);
  pgm::Evidence evidence;
  evidence.observe(1, 2);
  evidence.observe(3, 4);
  put(out / "fuzz_uai_evidence", "2014.evid",
      written([&](std::ostream& s) { pgm::write_uai_evidence(s, evidence); }));
  put(out / "fuzz_uai_evidence", "2006.evid", "2\n1 2 3 4\n");
  put(out / "fuzz_uai_evidence", "2010.evid", "2\n1 0 1\n2 1 2 3 4\n");
  put(out / "fuzz_uai_evidence", "empty.evid", "0\n");
  put(out / "fuzz_samples_csv", "samples.csv", written([&](std::ostream& s) {
        pgm::write_samples_csv(s, {{0, 1, 2, 3}, {{1, 2, 0, 4}, {0, -1, 1, -1}, {-1, -1, -1, 3}}});
      }));
  put(out / "fuzz_samples_csv", "columns.csv", "3, 1\r\n4,\r\n\r\n,2\n");

  const auto sum = pgm::solve(graph, evidence, pgm::Semiring::Sum);
  const auto max = pgm::solve(graph, evidence, pgm::Semiring::Max);
  put(out / "fuzz_uai_result", "pr.PR",
      written([&](std::ostream& s) { pgm::write_uai_result(s, pgm::UaiTask::PR, sum); }));
  put(out / "fuzz_uai_result", "mar.MAR",
      written([&](std::ostream& s) { pgm::write_uai_result(s, pgm::UaiTask::MAR, sum); }));
  put(out / "fuzz_uai_result", "map.MAP",
      written([&](std::ostream& s) { pgm::write_uai_result(s, pgm::UaiTask::MAP, max); }));
  put(out / "fuzz_uai_result", "2010.MPE",
      "MPE\n2\n4 0 2 1 4\n4 1 2 0 4\n-BEGIN-\nMPE\n1\n4 0 2 1 4\n");
}

void write_registration_seeds(const fs::path& out, const fs::path& source) {
  synth::CaseOptions options;
  options.body.target_vertices = fuzz_support::kSeedBodyVertices;
  options.frames = 3;
  options.frame.drop = {"RFHD"};
  // At 1,000 vertices (about 5 cm apart) the default 1-3 cm band around a marker holds none.
  options.prior_min_error = 0.0;
  options.prior_max_error = 0.2;
  const synth::Case demo = synth::make_case(options);
  const fs::path work = out / ".work";
  synth::write_case(work, demo);

  // C3D: the trial in every processor and storage the writer has, cut to a few markers.
  const MarkerTrial trial = cut(demo.trial, 3, 8);
  const std::pair<const char*, C3DWriteOptions> c3d[] = {
      {"intel-float.c3d", {C3DStorage::Float, C3DProcessor::Intel, "mm"}},
      {"dec-integer.c3d", {C3DStorage::Integer, C3DProcessor::DEC, "mm"}},
      {"mips-float.c3d", {C3DStorage::Float, C3DProcessor::MIPS, "m"}}};
  for (const auto& [name, c3d_options] : c3d) {
    write_c3d(work / name, trial, c3d_options);
    put(out / "fuzz_c3d", name, slurp(work / name));
  }
  put(out / "fuzz_trc", "trial.trc", trc_of(trial, 4));
  put(out / "fuzz_marker_csv", "trial.csv", csv_of(trial, 4));

  // Meshes: a piece of the body in each format the mesh readers take.
  const TriMesh piece = piece_of(demo.body.mesh, 24);
  write_obj(work / "piece.obj", piece);
  put(out / "fuzz_obj", "piece.obj", slurp(work / "piece.obj"));
  write_ply(work / "piece.ply", piece, {{Eigen::Vector3d(0.1, 0.2, 0.3), {255, 0, 0}}});
  put(out / "fuzz_ply", "ascii.ply", slurp(work / "piece.ply"));
  put(out / "fuzz_ply", "little.ply", binary_ply(piece, false));
  put(out / "fuzz_ply", "big.ply", binary_ply(piece, true));
  put(out / "fuzz_assimp_stl", "ascii.stl", ascii_stl(piece));
  put(out / "fuzz_assimp_stl", "binary.stl", binary_stl(piece));

  // Skeleton and motion as write_case wrote them (the AMC target reads them for this skeleton).
  put(out / "fuzz_asf", "skeleton.asf", slurp(work / "skeleton.asf"));
  put(out / "fuzz_amc", "motion.amc", slurp(work / "motion.amc"));

  // JSON files: priors and truth from write_case, a result from write_result, the marker set.
  put(out / "fuzz_priors_json", "priors.json", slurp(work / "priors.json"));
  put(out / "fuzz_manifest_csv", "manifest.csv",
      "trial,mesh,priors,frames,mesh_group,mesh_units\n"
      "trials/a.c3d,body.obj,priors.json,0:10:2,body,dm\n"
      "\"trials/b, \"\"quoted\"\".c3d\",/abs/body.obj,,,\"body helper\",\n");
  put(out / "fuzz_truth_json", "truth.json", slurp(work / "truth.json"));
  Registration result;
  for (const auto& [marker, vertex] : demo.priors) {
    PlacedMarker placed;
    placed.name = marker;
    placed.vertex = placed.prior_vertex = vertex;
    placed.step = 1;
    placed.confidence = 0.75;
    result.markers.push_back(placed);
    if (result.markers.size() == 4) break;
  }
  result.missing = {"RFHD"};
  write_result(work / "result.json", result, RunInfo{});
  put(out / "fuzz_result_json", "result.json", slurp(work / "result.json"));
  RunInfo fused;
  fused.frames = {3, 7};
  write_result(work / "frames.json", result, fused, {result, result});  // with "per_frame"
  put(out / "fuzz_result_json", "frames.json", slurp(work / "frames.json"));
  put(out / "fuzz_marker_set_json", "cmu41.json",
      slurp(source / "registration" / "data" / "cmu41.json"));

  // MakeHuman: the small rig of fuzz_support.hpp and a shape target in its format.
  put(out / "fuzz_makehuman_rig", "rig.mhskel", fuzz_support::kMakeHumanRig);
  put(out / "fuzz_makehuman_weights", "rig.mhw", fuzz_support::kMakeHumanWeights);
  put(out / "fuzz_makehuman_target", "shape.target",
      "# a shape target: index dx dy dz\n0 0.1 0 0\n3 -0.05 0.02 0.01\n999 1e-3 -2e-3 0\n");
  fs::remove_all(work);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: fuzz_seeds SEEDS_DIR SOURCE_DIR\n";
    return 2;
  }
  try {
    const fs::path out = argv[1];
    fs::remove_all(out);
    write_model_seeds(out, argv[2]);
    write_registration_seeds(out, argv[2]);
  } catch (const std::exception& e) {
    std::cerr << "fuzz_seeds: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
