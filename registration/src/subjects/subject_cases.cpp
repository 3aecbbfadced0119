// The evaluation's subjects, poses and marker frames (subjects.hpp).

#include <Eigen/Geometry>
#include <algorithm>
#include <numeric>
#include <random>

#include "pgm/error.hpp"
#include "registration/mesh_priors.hpp"
#include "registration/subjects.hpp"

namespace registration {
namespace {

constexpr double kDeg = M_PI / 180.0;
const Eigen::Vector3d kX(1, 0, 0), kY(0, 1, 0), kZ(0, 0, 1);

std::filesystem::path need(const std::filesystem::path& p) {
  if (!std::filesystem::exists(p)) throw pgm::Error(p.string() + ": not found");
  return p;
}

}  // namespace

const char* to_string(Half half) {
  return half == Half::Development ? "dev" : "test";
}

std::map<std::string, int> BaseBody::landmark_vertices() const {
  std::map<std::string, int> out;
  for (const Landmark& l : landmarks) out[l.marker] = l.vertex;
  return out;
}

BaseBody load_base_body(const std::filesystem::path& data_dir) {
  BaseBody b;
  MeshReadOptions o;
  o.units = LengthUnit::Decimetre;
  b.mesh = read_mesh(need(data_dir / "mesh/base.obj"), o);
  b.body = vertices_of_groups(b.mesh, {"body"});
  b.body_faces.V = b.mesh.V;
  std::vector<Eigen::Index> faces;
  const auto body_group = std::find(b.mesh.group_names.begin(), b.mesh.group_names.end(), "body");
  for (Eigen::Index f = 0; f < b.mesh.num_faces(); ++f)
    if (b.mesh.group_of_face[std::size_t(f)] == int(body_group - b.mesh.group_names.begin()))
      faces.push_back(f);
  b.body_faces.F = b.mesh.F(faces, Eigen::all);
  const auto mh = data_dir / "mesh/makehuman";
  const int n = int(b.mesh.num_vertices());
  b.rig = read_makehuman_rig(need(mh / "default.mhskel"), need(mh / "default_weights.mhw"), n);
  for (const auto& entry : std::filesystem::directory_iterator(need(mh / "targets")))
    if (entry.path().extension() == ".target")
      b.targets[entry.path().stem().string()] =
          read_makehuman_target(entry.path(), n, metres_per_unit(LengthUnit::Decimetre));
  b.landmarks = cmu41_landmarks(b.mesh.V, b.body, b.rig);
  return b;
}

Eigen::MatrixX3d shaped_vertices(const BaseBody& base, const SubjectSpec& subject) {
  std::vector<std::pair<const ShapeTarget*, double>> targets;
  for (const auto& [stem, w] : subject.targets) targets.emplace_back(&base.targets.at(stem), w);
  return apply_targets(base.mesh.V, targets);
}

std::vector<SubjectSpec> subjects(Half half) {
  const std::string male = "caucasian-male-young", female = "caucasian-female-young",
                    old = "caucasian-male-old",
                    tall = "male-young-averagemuscle-averageweight-maxheight",
                    small = "female-young-averagemuscle-averageweight-minheight",
                    heavy = "universal-female-young-averagemuscle-maxweight",
                    muscle = "universal-male-young-maxmuscle-averageweight",
                    thin_male = "universal-male-young-averagemuscle-minweight",
                    thin_female = "universal-female-young-minmuscle-minweight";
  if (half == Half::Development)
    return {{"dev-male", {{male, 1.0}, {tall, 0.15}}},
            {"dev-female", {{female, 1.0}, {small, 0.2}}},
            {"dev-heavy", {{female, 0.6}, {heavy, 1.0}}},
            {"dev-muscular", {{male, 0.7}, {muscle, 1.0}, {tall, 0.1}}}};
  return {{"test-old", {{old, 1.0}, {thin_male, 1.0}}},
          {"test-tall", {{male, 0.8}, {tall, 0.3}}},
          {"test-small", {{female, 0.9}, {small, 0.3}, {thin_female, 1.0}}},
          {"test-heavy", {{old, 0.5}, {male, 0.4}, {heavy, 1.0}, {muscle, 0.5}}}};
}

// Angles in degrees about the rest body's axes (X the subject's left, Y up, Z front): a thigh
// swings forward about -X, a shank bends back about +X, an arm rises sideways about +-Z.
std::vector<PoseSpec> poses(Half half) {
  const auto x = [](double d) { return Eigen::Vector3d(d * kDeg * kX); };
  const auto y = [](double d) { return Eigen::Vector3d(d * kDeg * kY); };
  const auto z = [](double d) { return Eigen::Vector3d(d * kDeg * kZ); };
  if (half == Half::Development)
    return {{"rest", {}},
            {"walk",
             {{"upperleg01.L", x(-25)},
              {"upperleg01.R", x(15)},
              {"lowerleg01.L", x(10)},
              {"lowerleg01.R", x(35)},
              {"upperarm01.L", x(15)},
              {"upperarm01.R", x(-20)},
              {"lowerarm01.R", x(-25)},
              {"spine04", y(5)}}},
            {"reach", {{"upperarm01.R", x(-100)}, {"lowerarm01.R", x(-15)}, {"spine03", x(10)}}},
            {"crouch",
             {{"upperleg01.L", x(-70)},
              {"upperleg01.R", x(-70)},
              {"lowerleg01.L", x(100)},
              {"lowerleg01.R", x(100)},
              {"foot.L", x(-25)},
              {"foot.R", x(-25)},
              {"spine05", x(25)},
              {"upperarm01.L", x(-40)},
              {"upperarm01.R", x(-40)}}}};
  return {{"t-pose", {{"upperarm01.L", z(45)}, {"upperarm01.R", z(-45)}}},
          {"arms-down", {{"upperarm01.L", z(-35)}, {"upperarm01.R", z(35)}}},
          {"walk",
           {{"upperleg01.R", x(-30)},
            {"upperleg01.L", x(20)},
            {"lowerleg01.L", x(45)},
            {"lowerleg01.R", x(15)},
            {"upperarm01.L", x(-25)},
            {"upperarm01.R", x(20)},
            {"lowerarm01.L", x(-30)},
            {"spine04", y(-6)}}},
          {"reach",
           {{"upperarm01.L", Eigen::Vector3d(x(-80) + z(30))},
            {"lowerarm01.L", x(-30)},
            {"spine03", x(15)}}},
          {"lunge",
           {{"upperleg01.L", x(-90)},
            {"lowerleg01.L", x(110)},
            {"upperleg01.R", x(-35)},
            {"lowerleg01.R", x(70)},
            {"spine05", x(30)},
            {"upperarm01.L", x(-60)},
            {"upperarm01.R", x(-60)},
            {"neck01", x(15)}}}};
}

BodyPose walking_pose(int k, int n) {
  const double phase = 2 * M_PI * double(k) / double(n), swing = std::sin(phase);
  const auto x = [](double d) { return Eigen::Vector3d(d * kDeg * kX); };
  return {{"upperleg01.L", x(-22 * swing)},
          {"upperleg01.R", x(22 * swing)},
          {"lowerleg01.L", x(8 + 30 * std::max(0.0, std::sin(phase + 1.2)))},
          {"lowerleg01.R", x(8 + 30 * std::max(0.0, -std::sin(phase + 1.2)))},
          {"upperarm01.L", x(18 * swing)},
          {"upperarm01.R", x(-18 * swing)},
          {"lowerarm01.L", x(-15 - 10 * std::max(0.0, -swing))},
          {"lowerarm01.R", x(-15 - 10 * std::max(0.0, swing))},
          {"spine04", Eigen::Vector3d(4 * swing * kDeg * kY)}};
}

SubjectFrame place_markers(const Eigen::MatrixX3d& V, const TriMesh& topology,
                           const std::vector<Landmark>& landmarks, const MarkerPlacement& placement,
                           unsigned frame_seed) {
  TriMesh posed;
  posed.V = V;
  posed.F = topology.F;
  const Eigen::MatrixX3d N = vertex_normals(posed);
  std::mt19937 subject_rng(placement.seed), rng(frame_seed * 7919u + placement.seed);
  std::uniform_real_distribution<double> offset(placement.offset_min, placement.offset_max),
      unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, placement.noise);
  // The lab: Z up (the body's Y), a random yaw about it, a random place on the floor.
  const Eigen::Matrix3d y_to_z = Eigen::AngleAxisd(M_PI / 2, kX).toRotationMatrix();
  const Eigen::Matrix3d yaw = Eigen::AngleAxisd(2 * M_PI * unit(rng), kZ).toRotationMatrix();
  const Eigen::Vector3d shift(4 * unit(rng) - 2, 4 * unit(rng) - 2, 1.0);
  std::vector<std::size_t> order(landmarks.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<char> drop(landmarks.size(), 0);
  const int n_missing = int(unit(rng) * (placement.max_missing + 1));
  for (int k = 0; k < n_missing; ++k) drop[std::size_t(unit(rng) * double(landmarks.size()))] = 1;

  std::vector<double> offsets(landmarks.size());  // per subject, the same for all its frames
  for (double& o : offsets) o = offset(subject_rng);
  SubjectFrame out;
  out.frame.positions.resize(3, Eigen::Index(order.size()));
  for (std::size_t c = 0; c < order.size(); ++c) {
    const Landmark& l = landmarks[order[c]];
    const Eigen::Vector3d n = N.row(l.vertex);
    Eigen::Vector3d p = V.row(l.vertex).transpose() + offsets[order[c]] * n;
    p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    out.frame.names.push_back(l.marker);
    const bool seen = !drop[order[c]];
    out.frame.valid.push_back(seen);
    out.frame.positions.col(Eigen::Index(c)) =
        seen ? Eigen::Vector3d(yaw * (y_to_z * p) + shift)
             : Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    out.truth[l.marker] = l.vertex;
  }
  return out;
}

const std::vector<std::string>& suite_prior_markers() {
  return paper_prior_markers();
}

namespace {

// A body vertex 10-30 mm from `centre`, drawn from rng.
int vertex_near(const BaseBody& base, const Eigen::Vector3d& centre, std::mt19937& rng,
                const std::string& name) {
  std::vector<int> ring;
  for (int v : base.body) {
    const double d = (base.mesh.V.row(v).transpose() - centre).norm();
    if (d >= 0.010 && d <= 0.030) ring.push_back(v);
  }
  if (ring.empty()) throw pgm::Error("rough_priors: no vertex 10-30 mm from " + name);
  return ring[std::uniform_int_distribution<std::size_t>(0, ring.size() - 1)(rng)];
}

}  // namespace

SuitePriors suite_priors_from_string(const std::string& name) {
  if (name == "rough") return SuitePriors::Rough;
  if (name == "proposed") return SuitePriors::Proposed;
  if (name == "truth") return SuitePriors::Truth;
  if (name == "truth-starts") return SuitePriors::TruthStarts;
  if (name == "rough-atlas") return SuitePriors::RoughAtlas;
  throw pgm::Error("suite priors are rough, proposed, truth, truth-starts or rough-atlas, not \"" +
                   name + "\"");
}

std::map<std::string, int> suite_priors(const BaseBody& base, SuitePriors source, unsigned seed) {
  switch (source) {
    case SuitePriors::Truth:
    case SuitePriors::TruthStarts:
      return base.landmark_vertices();
    case SuitePriors::Proposed: {
      return step_priors(propose_priors(base.mesh, base.body));
    }
    case SuitePriors::Rough:
    case SuitePriors::RoughAtlas:
      break;
  }
  return rough_priors(base, suite_prior_markers(), seed);
}

std::map<std::string, int> rough_places(const BaseBody& base, unsigned seed) {
  std::mt19937 rng(seed);
  std::map<std::string, int> out;
  const auto clicked = suite_prior_markers();
  for (const auto& [name, v] : propose_priors(base.mesh, base.body).priors)
    if (std::find(clicked.begin(), clicked.end(), name) == clicked.end())
      out[name] = vertex_near(base, base.mesh.V.row(v).transpose(), rng, name);
  return out;
}

std::map<std::string, int> rough_priors(const BaseBody& base, const std::vector<std::string>& names,
                                        unsigned seed) {
  const auto landmarks = base.landmark_vertices();
  std::mt19937 rng(seed);
  std::map<std::string, int> out;
  for (const std::string& name : names) {
    const auto it = landmarks.find(name);
    if (it == landmarks.end()) throw pgm::Error("rough_priors: no landmark for " + name);
    out[name] = vertex_near(base, base.mesh.V.row(it->second).transpose(), rng, name);
  }
  return out;
}

}  // namespace registration
