// Reading MakeHuman's rig (.mhskel + .mhw) and shape targets (.target).

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pgm/error.hpp"
#include "registration/makehuman.hpp"

namespace registration {
namespace {

nlohmann::json read_json(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw pgm::ParseError(path.string(), 0, "cannot open the file");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw pgm::ParseError(path.string(), 0, std::string("not valid JSON: ") + e.what());
  }
}

int vertex_id(const nlohmann::json& v, int num_vertices, const std::string& file,
              const std::string& where) {
  if (!v.is_number_integer() || v.get<long long>() < 0 || v.get<long long>() >= num_vertices)
    throw pgm::ParseError(
        file, 0,
        where + ": vertex " + v.dump() + " is not an id below " + std::to_string(num_vertices));
  return v.get<int>();
}

std::vector<int> joint_vertices(const nlohmann::json& joints, const nlohmann::json& name,
                                int num_vertices, const std::string& file,
                                const std::string& bone) {
  if (!name.is_string() || !joints.contains(name.get<std::string>()))
    throw pgm::ParseError(file, 0, "bone " + bone + ": unknown joint " + name.dump());
  const auto& list = joints[name.get<std::string>()];
  if (!list.is_array() || list.empty())
    throw pgm::ParseError(file, 0, "joint " + name.dump() + " lists no vertices");
  std::vector<int> out;
  for (const auto& v : list)
    out.push_back(vertex_id(v, num_vertices, file, "joint " + name.dump()));
  return out;
}

// Bones with parents first (the file lists them by name).
void order_parents_first(MakeHumanRig& rig, const std::vector<std::string>& parent_names,
                         const std::string& file) {
  std::map<std::string, int> index;
  for (std::size_t b = 0; b < rig.bones.size(); ++b) index[rig.bones[b].name] = int(b);
  std::vector<int> parent(rig.bones.size(), -1), order;
  for (std::size_t b = 0; b < rig.bones.size(); ++b) {
    if (parent_names[b].empty()) continue;
    const auto it = index.find(parent_names[b]);
    if (it == index.end())
      throw pgm::ParseError(file, 0,
                            "bone " + rig.bones[b].name + ": unknown parent " + parent_names[b]);
    parent[b] = it->second;
  }
  std::vector<int> state(rig.bones.size(), 0);  // 0 new, 1 on the stack, 2 placed
  const auto visit = [&](auto&& self, int b) -> void {
    if (state[std::size_t(b)] == 2) return;
    if (state[std::size_t(b)] == 1)
      throw pgm::ParseError(file, 0, "the bones' parents form a cycle at " + rig.bones[b].name);
    state[std::size_t(b)] = 1;
    if (parent[std::size_t(b)] >= 0) self(self, parent[std::size_t(b)]);
    state[std::size_t(b)] = 2;
    order.push_back(b);
  };
  for (std::size_t b = 0; b < rig.bones.size(); ++b) visit(visit, int(b));
  std::vector<int> new_index(rig.bones.size());
  for (std::size_t k = 0; k < order.size(); ++k) new_index[std::size_t(order[k])] = int(k);
  std::vector<MakeHumanBone> sorted;
  for (int b : order) {
    sorted.push_back(std::move(rig.bones[std::size_t(b)]));
    sorted.back().parent =
        parent[std::size_t(b)] < 0 ? -1 : new_index[std::size_t(parent[std::size_t(b)])];
  }
  rig.bones = std::move(sorted);
}

}  // namespace

int MakeHumanRig::find(const std::string& bone) const {
  for (std::size_t b = 0; b < bones.size(); ++b)
    if (bones[b].name == bone) return int(b);
  return -1;
}

Eigen::Vector3d MakeHumanRig::head(const Eigen::MatrixX3d& V, int bone) const {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int v : bones[std::size_t(bone)].head) sum += V.row(v).transpose();
  return sum / double(bones[std::size_t(bone)].head.size());
}

MakeHumanRig read_makehuman_rig(const std::filesystem::path& mhskel,
                                const std::filesystem::path& mhw, int num_vertices) {
  const std::string file = mhskel.string();
  const nlohmann::json skel = read_json(mhskel);
  if (!skel.contains("bones") || !skel["bones"].is_object() || !skel.contains("joints") ||
      !skel["joints"].is_object())
    throw pgm::ParseError(file, 0, "a .mhskel needs the objects \"bones\" and \"joints\"");
  const auto& joints = skel["joints"];
  MakeHumanRig rig;
  std::vector<std::string> parents;
  for (const auto& [name, def] : skel["bones"].items()) {
    if (!def.is_object() || !def.contains("head") || !def.contains("tail"))
      throw pgm::ParseError(file, 0, "bone " + name + " needs a head and a tail");
    MakeHumanBone bone;
    bone.name = name;
    bone.head = joint_vertices(joints, def["head"], num_vertices, file, name);
    bone.tail = joint_vertices(joints, def["tail"], num_vertices, file, name);
    const auto parent = def.value("parent", nlohmann::json());
    if (!parent.is_null() && !parent.is_string())
      throw pgm::ParseError(file, 0, "bone " + name + ": the parent is not a name");
    parents.push_back(parent.is_null() ? "" : parent.get<std::string>());
    rig.bones.push_back(std::move(bone));
  }
  if (rig.bones.empty()) throw pgm::ParseError(file, 0, "no bones");
  order_parents_first(rig, parents, file);

  const std::string wfile = mhw.string();
  const nlohmann::json w = read_json(mhw);
  if (!w.contains("weights") || !w["weights"].is_object())
    throw pgm::ParseError(wfile, 0, "a .mhw needs the object \"weights\"");
  for (const auto& [name, list] : w["weights"].items()) {
    const int b = rig.find(name);
    if (b < 0) throw pgm::ParseError(wfile, 0, "weights for unknown bone " + name);
    if (!list.is_array()) throw pgm::ParseError(wfile, 0, "bone " + name + ": weights not a list");
    for (const auto& pair : list) {
      if (!pair.is_array() || pair.size() != 2 || !pair[1].is_number() ||
          !(pair[1].get<double>() >= 0.0))
        throw pgm::ParseError(wfile, 0, "bone " + name + ": a weight is not [vertex, w >= 0]");
      rig.bones[std::size_t(b)].weights.emplace_back(
          vertex_id(pair[0], num_vertices, wfile, "bone " + name), pair[1].get<double>());
    }
  }
  return rig;
}

ShapeTarget read_makehuman_target(const std::filesystem::path& path, int num_vertices,
                                  double metres_per_unit) {
  std::ifstream in(path);
  if (!in) throw pgm::ParseError(path.string(), 0, "cannot open the file");
  ShapeTarget t;
  std::string line;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream s(line);
    long long index = 0;
    Eigen::Vector3d d;
    if (!(s >> index)) {
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      throw pgm::ParseError(path.string(), number, "expected 'index dx dy dz'");
    }
    std::string rest;
    if (!(s >> d.x() >> d.y() >> d.z()) || (s >> rest) || !d.allFinite())
      throw pgm::ParseError(path.string(), number, "expected 'index dx dy dz' with finite offsets");
    if (index < 0 || index >= num_vertices)
      throw pgm::ParseError(
          path.string(), number,
          "vertex " + std::to_string(index) + " is not below " + std::to_string(num_vertices));
    t.vertices.push_back(int(index));
    t.offsets.push_back(d * metres_per_unit);
  }
  if (t.vertices.empty()) throw pgm::ParseError(path.string(), 0, "no offsets in the target");
  return t;
}

Eigen::MatrixX3d apply_targets(const Eigen::MatrixX3d& V,
                               const std::vector<std::pair<const ShapeTarget*, double>>& targets) {
  Eigen::MatrixX3d out = V;
  for (const auto& [target, weight] : targets)
    for (std::size_t k = 0; k < target->vertices.size(); ++k)
      out.row(target->vertices[k]) += weight * target->offsets[k].transpose();
  return out;
}

}  // namespace registration
