#include "paper/frame_state.hpp"

#include <algorithm>

#include "pgm/error.hpp"
#include "registration/prior.hpp"

namespace registration::detail {

namespace {

// M_p of a part. With a skeleton: M_p = G Q_p, G fitted once on the root part (where Q is the
// root's). Without one: fitted on the placed markers of the part and its connecting marker,
// widening to the parent part, then to every placed marker, until the rotation is determined.
Eigen::Matrix3d part_rotation(const CandidateSurface& surface, const MarkerSet& set, FrameState& st,
                              int part) {
  if (!st.part_bone.empty() && part != set.root_part()) {
    if (!st.skeleton_to_frame)
      st.skeleton_to_frame = part_rotation(surface, set, st, set.root_part()) *
                             st.part_bone[std::size_t(set.root_part())].transpose();
    return *st.skeleton_to_frame * st.part_bone[std::size_t(part)];
  }
  std::vector<int> used;
  const auto add = [&](int m) {
    if (st.vertex[std::size_t(m)] >= 0 && std::find(used.begin(), used.end(), m) == used.end())
      used.push_back(m);
  };
  const auto fit = [&]() -> std::optional<Eigen::Matrix3d> {
    Eigen::Matrix3Xd x(3, Eigen::Index(used.size())), z(3, Eigen::Index(used.size()));
    for (std::size_t k = 0; k < used.size(); ++k) {
      x.col(Eigen::Index(k)) = surface.position(st.vertex[std::size_t(used[k])]).transpose();
      z.col(Eigen::Index(k)) = st.z[std::size_t(used[k])];
    }
    return fit_rotation(x, z);
  };
  for (int p = part; p >= 0; p = set.part(p).parent) {
    for (int m : set.part(p).markers) add(m);
    if (set.part(p).connecting >= 0) add(set.part(p).connecting);
    if (auto r = fit()) return *r;
  }
  for (std::size_t m = 0; m < set.size(); ++m) add(int(m));
  if (auto r = fit()) return *r;
  throw pgm::Error("cannot orient body part " + set.part(part).name +
                   ": the placed markers are collinear");
}

}  // namespace

FrameState::FrameState(const MarkerSet& set, const BoneRotations* bones) {
  if (bones)
    for (const BodyPartDef& part : set.parts())
      part_bone.push_back(bone_rotation(*bones, part.bone, "part " + part.name));
  present.assign(set.size(), 0);
  z.assign(set.size(), Eigen::Vector3d::Zero());
  vertex.assign(set.size(), -1);
  prior.assign(set.size(), -1);
}

Eigen::Vector3d estimate_prior(const CandidateSurface& surface, const MarkerSet& set,
                               FrameState& st, int n) {
  const auto usable = [&](int m) {
    return m != n && st.present[std::size_t(m)] && st.has_position(m);
  };
  const auto mesh_pos = [&](int m) -> Eigen::Vector3d {
    return surface.position(st.mesh_vertex(m));
  };
  // Point 1-3: the part, a positioned marker m_s of it, and the pivot m_p joining it to its parent
  // (or, for the root part or a part whose connecting marker is not positioned, another of its
  // positioned markers). A part with none positioned borrows its parent's.
  for (int p = set.part_of(n); p >= 0; p = set.part(p).parent) {
    const BodyPartDef& part = set.part(p);
    int pivot = part.connecting >= 0 && usable(part.connecting) ? part.connecting : -1;
    if (pivot < 0)
      for (int m : st.positioned)
        if (set.part_of(m) == p && usable(m)) {
          pivot = m;
          break;
        }
    if (pivot < 0) continue;
    const Eigen::Vector3d z_p = st.z[std::size_t(pivot)], z_n = st.z[std::size_t(n)] - z_p;
    // m_s: of the part's positioned markers, the one seen in the direction closest to m_n's, so
    // the rotation M_a is the smallest.
    int s_best = -1;
    double best_cos = -2.0;
    for (int m : part.markers) {
      if (m == pivot || !usable(m)) continue;
      const Eigen::Vector3d z_s = st.z[std::size_t(m)] - z_p;
      const Eigen::Vector3d x_s = mesh_pos(m) - mesh_pos(pivot);
      if (z_s.norm() < 1e-9 || x_s.norm() < 1e-9) continue;
      const double c = z_n.norm() > 0.0 ? z_s.dot(z_n) / (z_s.norm() * z_n.norm()) : 1.0;
      if (c > best_cos) best_cos = c, s_best = m;
    }
    const Eigen::Matrix3d m_p = part_rotation(surface, set, st, p);
    if (s_best < 0)  // only the pivot is known: carry the marker vector over, rotated and scaled
      return mesh_pos(pivot) + st.scale * (m_p.transpose() * z_n);
    // Points 4-6.
    return rotation_rule(mesh_pos(pivot), mesh_pos(s_best), z_p, st.z[std::size_t(s_best)],
                         st.z[std::size_t(n)], m_p);
  }
  throw pgm::Error("no positioned marker to place " + set.marker(n) + " from");
}

}  // namespace registration::detail
