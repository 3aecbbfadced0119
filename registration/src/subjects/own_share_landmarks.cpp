// A real trial's landmarks for the markers CMU's guide places only somewhere along a segment
// (subjects.hpp, own_share_landmarks).

#include <algorithm>
#include <array>
#include <functional>
#include <limits>
#include <optional>

#include "../bodyfit/hip_centre.hpp"
#include "registration/subjects.hpp"

namespace registration {
namespace {

using Vec = Eigen::Vector3d;

// A segment marker and the two ends of the bone it is measured along (the hip: the centre from
// the waist markers; a name pair: their midpoint).
struct AlongBone {
  const char* marker;
  std::array<const char*, 2> from, to;
};
constexpr AlongBone kAlongBone[] = {
    {"THI", {"hip", nullptr}, {"KNE", nullptr}},
    {"SHN", {"KNE", nullptr}, {"ANK", nullptr}},
    {"UPA", {"SHO", nullptr}, {"ELB", nullptr}},
    {"FRM", {"ELB", nullptr}, {"WRA", "WRB"}},
};

// A marker's position by name, null where missing.
using Lookup = std::function<const Vec*(const std::string&)>;

std::optional<Vec> bone_end(const std::array<const char*, 2>& end, const std::string& side,
                            const Lookup& at) {
  if (std::string(end[0]) == "hip")
    return detail::hip_from_waist(at("LFWT"), at("RFWT"), at("LBWT"), at("RBWT"), side == "L");
  const Vec* a = at(side + end[0]);
  if (!a) return std::nullopt;
  if (!end[1]) return *a;
  const Vec* b = at(side + end[1]);
  if (!b) return std::nullopt;
  return Vec(0.5 * (*a + *b));
}

// The share of the way from `a` to `b` of p's projection on that line.
double share(const Vec& p, const Vec& a, const Vec& b) {
  return (p - a).dot(b - a) / (b - a).squaredNorm();
}

}  // namespace

std::map<std::string, int> own_share_landmarks(const BaseBody& base, const MarkerFrame& frame) {
  std::map<std::string, int> out = base.landmark_vertices();
  // The template's markers: their landmark vertices, one marker offset (11 mm, the middle of the
  // subjects' 8-14) off the skin, as a marker stands on them.
  const Eigen::MatrixX3d normals = vertex_normals(base.body_faces);
  std::map<std::string, Vec> on_template;
  for (const auto& [name, v] : out)
    on_template[name] = base.mesh.V.row(v).transpose() + 0.011 * normals.row(v).transpose();
  std::map<std::string, Vec> in_frame;
  for (std::size_t c = 0; c < frame.names.size(); ++c)
    if (frame.valid[c] && frame.positions.col(Eigen::Index(c)).allFinite())
      in_frame[frame.names[c]] = frame.positions.col(Eigen::Index(c));
  const auto lookup = [](const std::map<std::string, Vec>& m) -> Lookup {
    return [&m](const std::string& name) -> const Vec* {
      const auto it = m.find(name);
      return it == m.end() ? nullptr : &it->second;
    };
  };
  for (const std::string side : {"L", "R"})
    for (const AlongBone& along : kAlongBone) {
      const std::string name = side + along.marker;
      const auto it = in_frame.find(name);
      const auto a = bone_end(along.from, side, lookup(in_frame));
      const auto b = bone_end(along.to, side, lookup(in_frame));
      const auto ta = bone_end(along.from, side, lookup(on_template));
      const auto tb = bone_end(along.to, side, lookup(on_template));
      if (it == in_frame.end() || !a || !b || !ta || !tb || (*b - *a).norm() < 1e-6 ||
          (*tb - *ta).norm() < 1e-6)
        continue;
      // Kept on the segment: a mislabelled marker is not followed past the joints.
      const double own = std::clamp(share(it->second, *a, *b), 0.05, 0.95);
      const int landmark = out.at(name);
      const Vec moved = base.mesh.V.row(landmark).transpose() +
                        (own - share(on_template.at(name), *ta, *tb)) * (*tb - *ta);
      double best = std::numeric_limits<double>::infinity();
      for (int v : base.body)
        if (const double d = (base.mesh.V.row(v).transpose() - moved).squaredNorm(); d < best)
          best = d, out[name] = v;
    }
  return out;
}

}  // namespace registration
