// The registration on the shared real data: CMU trials onto the MakeHuman mesh base.obj, with
// priors this test picks on the mesh the way a person would click them (by landmark rules on a
// standing mesh: Y up, facing +Z, the subject's left at +X).

#include <gtest/gtest.h>

#include <iostream>

#include "registration/frame_choice.hpp"
#include "registration/registrar.hpp"
#include "registration/result_io.hpp"
#include "test_support.hpp"

using namespace registration;

namespace {

constexpr const char* kMesh = "mesh/base.obj";

struct Landmarks {
  TriMesh mesh;
  std::vector<int> candidates;
  double floor = 0.0, height = 0.0, mid_z = 0.0;
};

Landmarks load_base_mesh() {
  Landmarks l;
  MeshReadOptions o;
  o.units = LengthUnit::Decimetre;
  l.mesh = read_mesh(test_support::data_file(kMesh), o);
  l.candidates = vertices_of_groups(l.mesh, {"body"});
  double top = -INFINITY, z_sum = 0.0;
  l.floor = INFINITY;
  for (int v : l.candidates) {
    l.floor = std::min(l.floor, l.mesh.V(v, 1));
    top = std::max(top, l.mesh.V(v, 1));
    z_sum += l.mesh.V(v, 2);
  }
  l.height = top - l.floor;
  l.mid_z = z_sum / double(l.candidates.size());
  return l;
}

// The candidate in the band y = floor + fy * height (+- 1.5%) and x = fx * height (+- 2%) that
// goes furthest along `dir`; with fx unset, the whole width of the given side (sign of dir.x).
int pick(const Landmarks& l, double fy, std::optional<double> fx, const Eigen::Vector3d& dir) {
  int best = -1;
  double best_score = -INFINITY;
  for (int v : l.candidates) {
    const Eigen::Vector3d p = l.mesh.V.row(v);
    if (std::abs(p.y() - l.floor - fy * l.height) > 0.015 * l.height) continue;
    if (fx && std::abs(p.x() - *fx * l.height) > 0.02 * l.height) continue;
    if (!fx && p.x() * dir.x() <= 0.0) continue;
    const double s = p.dot(dir);
    if (s > best_score) best_score = s, best = v;
  }
  return best;
}

std::map<std::string, int> clicked_priors(const Landmarks& l) {
  const Eigen::Vector3d front(0, 0, 1), back(0, 0, -1), up(0, 1, 0), left(1, 0, 0), right(-1, 0, 0);
  std::map<std::string, int> p{
      {"CLAV", pick(l, 0.815, 0.0, front)},  {"STRN", pick(l, 0.72, 0.0, front)},
      {"C7", pick(l, 0.835, 0.0, back)},     {"T10", pick(l, 0.70, 0.0, back)},
      {"LFWT", pick(l, 0.575, 0.07, front)}, {"RFWT", pick(l, 0.575, -0.07, front)},
      {"LBWT", pick(l, 0.58, 0.05, back)},   {"RBWT", pick(l, 0.58, -0.05, back)},
      {"LFHD", pick(l, 0.94, 0.03, front)},  {"RFHD", pick(l, 0.94, -0.03, front)},
      {"LSHO", pick(l, 0.83, 0.10, up)},     {"RSHO", pick(l, 0.83, -0.10, up)},
      {"LELB", pick(l, 0.71, {}, left)},     {"RELB", pick(l, 0.71, {}, right)},
      {"LKNE", pick(l, 0.28, {}, left)},     {"RKNE", pick(l, 0.28, {}, right)},
  };
  for (const auto& [name, v] : p) EXPECT_GE(v, 0) << "no vertex for " << name;
  return p;
}

class RealTrial : public ::testing::TestWithParam<const char*> {};

}  // namespace

TEST_P(RealTrial, RegistersOntoTheBaseMesh) {
  SKIP_WITHOUT_DATA(kMesh);
  const std::string trial_file = std::string("mocap/") + GetParam();
  SKIP_WITHOUT_DATA(trial_file);
  const Landmarks l = load_base_mesh();
  const auto priors = clicked_priors(l);
  // Priors go through their file format as a user's would.
  const auto dir = test_support::temp_dir("real-priors");
  write_priors(dir / "priors.json", priors);
  ASSERT_EQ(read_priors(dir / "priors.json"), priors);

  const MarkerSet& set = MarkerSet::cmu41();
  const Registrar reg(l.mesh, l.candidates, set, priors);
  const MarkerTrial trial = read_c3d(test_support::data_file(trial_file));
  const std::size_t frame = least_flexion_frame(trial, set);
  const Registration r = reg.run(trial.frame(frame));
  EXPECT_EQ(r.markers.size() + r.missing.size(), 41u);
  EXPECT_GE(r.markers.size(), 38u) << "frame " << frame;
  // CMU subjects are not the mesh's size; the scale says by how much (within a plausible range).
  EXPECT_GT(r.scale, 0.75);
  EXPECT_LT(r.scale, 1.3);

  // Coarse regions (real data has no ground truth): heads high, feet low, sides right.
  int checked = 0, wrong = 0;
  std::string wrong_list;
  for (const PlacedMarker& m : r.markers) {
    const Eigen::Vector3d p = l.mesh.V.row(m.vertex);
    const double fy = (p.y() - l.floor) / l.height;
    bool ok = true;
    if (m.name.ends_with("HD")) ok = fy > 0.85;
    if (m.name.ends_with("HEE") || m.name.ends_with("TOE") || m.name.ends_with("MT5") ||
        m.name.ends_with("ANK"))
      ok = fy < 0.15;
    if (m.name.ends_with("KNE")) ok = fy > 0.15 && fy < 0.40;
    if (m.name.size() == 4 && (m.name[0] == 'L' || m.name[0] == 'R') && m.name != "RBAC")
      ok = ok && (m.name[0] == 'L' ? p.x() > -0.02 : p.x() < 0.02);
    ++checked;
    if (!ok) ++wrong, wrong_list += " " + m.name;
  }
  std::cout << GetParam() << " frame " << frame << ": " << r.markers.size() << " placed, scale "
            << r.scale << ", " << r.seconds << " s, out of region:" << wrong_list << "\n";
  // The paper's method as written misplaces some distal markers on real data; most
  // land in the right region.
  EXPECT_LE(wrong, checked / 5) << wrong_list;
}

INSTANTIATE_TEST_SUITE_P(Cmu, RealTrial, ::testing::Values("07_01.c3d", "16_07.c3d", "85_02.c3d"),
                         [](const auto& info) {
                           std::string n = info.param;
                           return n.substr(0, n.find('.'));
                         });
