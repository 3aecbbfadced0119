#include "registration/registrar.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

#include "mrf/map_solver.hpp"
#include "pgm/build.hpp"
#include "pgm/error.hpp"
#include "registration/body_geodesic.hpp"
#include "registration/prior.hpp"

namespace registration {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Extent of the candidate vertices along their bounding box's longest side.
double candidate_height(const Eigen::MatrixX3d& V, const std::vector<int>& candidates) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (int v : candidates) {
    lo = lo.cwiseMin(V.row(v).transpose());
    hi = hi.cwiseMax(V.row(v).transpose());
  }
  return (hi - lo).maxCoeff();
}

}  // namespace

const Eigen::Matrix3d& bone_rotation(const BoneRotations& bones, const std::string& bone,
                                     const std::string& user) {
  if (bone.empty()) throw pgm::Error("the marker set's " + user + " names no skeleton bone");
  const auto it = bones.find(bone);
  if (it == bones.end())
    throw pgm::Error("the skeleton has no bone \"" + bone + "\" (for the marker set's " + user +
                     ")");
  return it->second;
}

Method method_from_string(const std::string& name) {
  if (name == "paper") return Method::Paper;
  if (name == "articulated") return Method::Articulated;
  throw pgm::Error("unknown method \"" + name + "\" (known: paper, articulated)");
}

const char* to_string(Method method) {
  switch (method) {
    case Method::Paper:
      return "paper";
    case Method::Articulated:
      return "articulated";
  }
  return "?";
}

const PlacedMarker* Registration::find(const std::string& name) const {
  for (const PlacedMarker& m : markers)
    if (m.name == name) return &m;
  return nullptr;
}

BoneRotations bone_rotations(const Skeleton& skeleton, const Pose& pose) {
  BoneRotations out;
  for (std::size_t b = 0; b < skeleton.bones.size(); ++b)
    out.emplace(skeleton.bones[b].name, pose.rotation.at(b));
  return out;
}

// What one frame's registration knows about each marker-set marker so far.
struct Registrar::FrameState {
  std::vector<char> present;
  std::vector<Eigen::Vector3d> z;          // marker positions (frame, metres)
  std::vector<int> vertex;                 // found vertex, or -1
  std::vector<int> prior;                  // O_k vertex, or -1
  std::vector<int> positioned;             // markers in the order they got a prior or a vertex
  std::vector<Eigen::Matrix3d> part_bone;  // with a skeleton: each part's bone rotation
  std::optional<Eigen::Matrix3d> skeleton_to_frame;  // G: skeleton axes -> frame axes
  double scale = 1.0;

  bool has_position(int m) const {
    return vertex[std::size_t(m)] >= 0 || prior[std::size_t(m)] >= 0;
  }
  int mesh_vertex(int m) const {
    return vertex[std::size_t(m)] >= 0 ? vertex[std::size_t(m)] : prior[std::size_t(m)];
  }
};

Registrar::Registrar(const TriMesh& mesh, std::vector<int> candidates, MarkerSet set,
                     std::map<std::string, int> priors, RegistrationOptions options)
    : V_(mesh.V),
      candidates_(std::move(candidates)),
      index_(mesh, candidates_),
      set_(std::move(set)),
      options_(std::move(options)) {
  if (!(options_.delta_frac > 0.0) || !(options_.sigma_frac > 0.0) ||
      !std::isfinite(options_.delta_frac) || !std::isfinite(options_.sigma_frac))
    throw pgm::Error("delta and sigma fractions must be positive and finite");
  const auto in_range = [](double v, double lo, double hi) { return v >= lo && v <= hi; };
  if (!in_range(options_.marker_offset, 0.0, 0.1) || !in_range(options_.joint_weight, 0.0, 1e3) ||
      !in_range(options_.fit_scale_range, 0.0, 0.5))
    throw pgm::Error(
        "marker offset (0-0.1 m), joint weight (0-1000) and scale range (0-0.5) out of range");
  if (candidates_.empty()) throw pgm::Error("no candidate vertices");
  state_of_vertex_.assign(std::size_t(V_.rows()), -1);
  for (std::size_t s = 0; s < candidates_.size(); ++s)
    state_of_vertex_[std::size_t(candidates_[s])] = int(s);
  for (const auto& [name, v] : priors) {
    const int m = set_.find(name);
    if (m < 0)
      throw pgm::Error("priors: unknown marker " + name + " (not in marker set " + set_.name() +
                       ")");
    if (v < 0 || v >= V_.rows())
      throw pgm::Error("priors: vertex " + std::to_string(v) + " of " + name +
                       " is out of range (the mesh has " + std::to_string(V_.rows()) +
                       " vertices)");
    if (state_of_vertex_[std::size_t(v)] < 0)
      throw pgm::Error("priors: vertex " + std::to_string(v) + " of " + name +
                       " is not a candidate vertex (outside the selected mesh groups)");
    priors_[m] = v;
  }
  if (priors_.size() < 3)
    throw pgm::Error("priors: at least three markers are needed, got " +
                     std::to_string(priors_.size()));
  height_ = candidate_height(V_, candidates_);
  P_.resize(Eigen::Index(candidates_.size()), 3);
  N_.resize(Eigen::Index(candidates_.size()), 3);
  const Eigen::MatrixX3d normals = vertex_normals(mesh);
  for (std::size_t s = 0; s < candidates_.size(); ++s) {
    P_.row(Eigen::Index(s)) = V_.row(candidates_[s]);
    N_.row(Eigen::Index(s)) = normals.row(candidates_[s]);
  }
}

Eigen::Matrix3d Registrar::part_rotation(FrameState& st, int part) const {
  // With a skeleton: M_p = G Q_p, G fitted once on the root part (where Q is the root's).
  if (!st.part_bone.empty() && part != set_.root_part()) {
    if (!st.skeleton_to_frame)
      st.skeleton_to_frame = part_rotation(st, set_.root_part()) *
                             st.part_bone[std::size_t(set_.root_part())].transpose();
    return *st.skeleton_to_frame * st.part_bone[std::size_t(part)];
  }
  // Without one: fit the placed markers of the part and its connecting marker, widening to the
  // parent part, then to every placed marker, until the rotation is determined.
  std::vector<int> used;
  const auto add = [&](int m) {
    if (st.vertex[std::size_t(m)] >= 0 && std::find(used.begin(), used.end(), m) == used.end())
      used.push_back(m);
  };
  const auto fit = [&]() -> std::optional<Eigen::Matrix3d> {
    Eigen::Matrix3Xd x(3, Eigen::Index(used.size())), z(3, Eigen::Index(used.size()));
    for (std::size_t k = 0; k < used.size(); ++k) {
      x.col(Eigen::Index(k)) = V_.row(st.vertex[std::size_t(used[k])]).transpose();
      z.col(Eigen::Index(k)) = st.z[std::size_t(used[k])];
    }
    return fit_rotation(x, z);
  };
  for (int p = part; p >= 0; p = set_.part(p).parent) {
    for (int m : set_.part(p).markers) add(m);
    if (set_.part(p).connecting >= 0) add(set_.part(p).connecting);
    if (auto r = fit()) return *r;
  }
  for (std::size_t m = 0; m < set_.size(); ++m) add(int(m));
  if (auto r = fit()) return *r;
  throw pgm::Error("cannot orient body part " + set_.part(part).name +
                   ": the placed markers are collinear");
}

Eigen::Vector3d Registrar::estimate_prior(FrameState& st, int n) const {
  const auto usable = [&](int m) {
    return m != n && st.present[std::size_t(m)] && st.has_position(m);
  };
  const auto mesh_pos = [&](int m) -> Eigen::Vector3d { return V_.row(st.mesh_vertex(m)); };
  // Point 1-3: the part, a positioned marker m_s of it, and the pivot m_p joining it to its parent
  // (or, for the root part or a part whose connecting marker is not positioned, another of its
  // positioned markers). A part with none positioned borrows its parent's.
  for (int p = set_.part_of(n); p >= 0; p = set_.part(p).parent) {
    const BodyPartDef& part = set_.part(p);
    int pivot = part.connecting >= 0 && usable(part.connecting) ? part.connecting : -1;
    if (pivot < 0)
      for (int m : st.positioned)
        if (set_.part_of(m) == p && usable(m)) {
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
    const Eigen::Matrix3d m_p = part_rotation(st, p);
    if (s_best < 0)  // only the pivot is known: carry the marker vector over, rotated and scaled
      return mesh_pos(pivot) + st.scale * (m_p.transpose() * z_n);
    // Points 4-6.
    return rotation_rule(mesh_pos(pivot), mesh_pos(s_best), z_p, st.z[std::size_t(s_best)],
                         st.z[std::size_t(n)], m_p);
  }
  throw pgm::Error("no positioned marker to place " + set_.marker(n) + " from");
}

Registration Registrar::run(const MarkerFrame& frame, const BoneRotations* bones) const {
  const auto t_start = Clock::now();
  Registration r = run_paper(frame, bones);
  if (options_.method == Method::Articulated) refine(frame, bones, r);
  r.method = options_.method;
  r.seconds = seconds_since(t_start);
  return r;
}

Registration Registrar::run_paper(const MarkerFrame& frame, const BoneRotations* bones) const {
  const auto t_start = Clock::now();
  const std::size_t nm = set_.size();
  FrameState st;
  if (bones)
    for (const BodyPartDef& part : set_.parts())
      st.part_bone.push_back(bone_rotation(*bones, part.bone, "part " + part.name));
  st.present.assign(nm, 0);
  st.z.assign(nm, Eigen::Vector3d::Zero());
  st.vertex.assign(nm, -1);
  st.prior.assign(nm, -1);

  Registration out;
  out.height = height_;
  out.sigma = options_.sigma_frac * height_;
  out.delta = options_.delta_frac * height_;
  for (std::size_t c = 0; c < frame.names.size(); ++c) {
    const int m = set_.find(frame.names[c]);
    if (m < 0) {
      out.ignored.push_back(frame.names[c]);
      continue;
    }
    const Eigen::Vector3d p = frame.positions.col(Eigen::Index(c));
    if (st.present[std::size_t(m)] || !frame.valid[c] || !p.allFinite()) continue;
    st.present[std::size_t(m)] = 1;
    st.z[std::size_t(m)] = p;
  }
  for (std::size_t m = 0; m < nm; ++m)
    if (!st.present[m]) out.missing.push_back(set_.marker(int(m)));

  // Steps: the present prior markers, then the marker set's steps less what is placed or absent.
  std::vector<std::vector<int>> steps(1);
  for (const auto& [m, v] : priors_)
    if (st.present[std::size_t(m)]) steps[0].push_back(m);
  if (steps[0].size() < 3)
    throw pgm::Error("only " + std::to_string(steps[0].size()) +
                     " of the prior markers are present in the frame; at least three are needed");
  // Join order within the first step follows the marker set's steps (connecting markers first).
  std::vector<int> rank(nm, int(nm));
  {
    int r = 0;
    for (const auto& step : set_.steps())
      for (int m : step) rank[std::size_t(m)] = r++;
  }
  std::stable_sort(steps[0].begin(), steps[0].end(),
                   [&](int a, int b) { return rank[std::size_t(a)] < rank[std::size_t(b)]; });
  for (const auto& step : set_.steps()) {
    std::vector<int> s;
    for (int m : step)
      if (st.present[std::size_t(m)] && !priors_.count(m)) s.push_back(m);
    if (!s.empty()) steps.push_back(std::move(s));
  }

  const auto z_of = [&](int m) -> Eigen::Vector3d { return st.z[std::size_t(m)]; };
  const auto x_of = [&](int m) -> Eigen::Vector3d { return V_.row(st.mesh_vertex(m)); };
  const auto present = [&](int m) { return bool(st.present[std::size_t(m)]); };

  // Scale s from the first step's priors: the ratio of summed body-tree lengths, mesh over
  // markers, over all pairs (long paths dominate, so rough priors matter little).
  for (int m : steps[0]) {
    st.prior[std::size_t(m)] = priors_.at(m);
    st.positioned.push_back(m);
  }
  {
    const auto in_step1 = [&](int m) { return st.prior[std::size_t(m)] >= 0; };
    double mesh_sum = 0.0, marker_sum = 0.0;
    for (std::size_t i = 0; i < steps[0].size(); ++i)
      for (std::size_t j = i + 1; j < steps[0].size(); ++j) {
        const BodyPath path = body_path(set_, steps[0][i], steps[0][j], in_step1);
        mesh_sum += path_length(path, x_of);
        marker_sum += path_length(path, z_of);
      }
    if (!(marker_sum > 0.0) || !(mesh_sum > 0.0))
      throw pgm::Error("the prior markers all sit at one point; cannot scale");
    st.scale = mesh_sum / marker_sum;
  }
  out.scale = st.scale;

  std::vector<int> node_marker;  // MRF node -> marker
  pgm::SpanningTree tree;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const auto t_step = Clock::now();
    const std::vector<int>& step = steps[k];
    // O_k: priors for the first step, the rotation rule for later ones (in step order, so a
    // marker may build on one placed earlier in the same step).
    if (k > 0)
      for (int m : step) {
        st.prior[std::size_t(m)] = index_.nearest(estimate_prior(st, m));
        st.positioned.push_back(m);
      }
    const std::size_t n_old = node_marker.size();
    node_marker.insert(node_marker.end(), step.begin(), step.end());
    const std::size_t n = node_marker.size();

    // The tree: Prim from CLAV over marker body-tree distances, continued from the last step's.
    std::vector<double> w(n * n, 0.0);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j)
        w[i * n + j] = w[j * n + i] =
            path_length(body_path(set_, node_marker[i], node_marker[j], present), z_of);
    if (k == 0) {
      const auto root = std::find(node_marker.begin(), node_marker.end(), set_.root_marker());
      tree = pgm::minimum_spanning_tree(
          int(n), w, root == node_marker.end() ? 0 : int(root - node_marker.begin()));
    } else {
      tree = pgm::extend_spanning_tree(tree, int(n), w);
    }

    // Earlier markers are evidence; this step's have eq. 1 around O_k.
    std::vector<detail::MapNode> nodes(n);
    for (std::size_t i = 0; i < n; ++i) {
      const int m = node_marker[i];
      if (i < n_old) {
        nodes[i].fixed = state_of_vertex_[std::size_t(st.vertex[std::size_t(m)])];
      } else {
        nodes[i].centre = V_.row(st.prior[std::size_t(m)]);
        nodes[i].start = state_of_vertex_[std::size_t(st.prior[std::size_t(m)])];
      }
    }
    // Eq. 2 on every tree edge that touches this step's markers; waypoints are the connecting
    // markers' vertices (placed, or their O_k while in this step).
    const auto waypoint_ok = [&](int m) { return present(m) && st.has_position(m); };
    std::vector<detail::MapEdge> edges;
    for (const auto& [u, v] : tree.edges) {
      if (std::size_t(u) < n_old && std::size_t(v) < n_old) continue;
      const BodyPath path =
          body_path(set_, node_marker[std::size_t(u)], node_marker[std::size_t(v)], waypoint_ok);
      detail::MapEdge e;
      e.u = u;
      e.v = v;
      e.a = st.scale * path_length(path, z_of);
      e.straight = path.via.empty();
      if (!e.straight) {
        e.first = x_of(path.via.front());
        e.last = x_of(path.via.back());
        for (std::size_t q = 0; q + 1 < path.via.size(); ++q)
          e.inner += (x_of(path.via[q + 1]) - x_of(path.via[q])).norm();
      }
      edges.push_back(e);
    }
    const detail::MapSolution map =
        detail::solve_map(P_, nodes, edges, out.sigma, out.delta, options_.kernel);

    StepReport report;
    report.edges = edges.size();
    report.states_kept = map.states_kept;
    report.states_total = map.states_total;
    report.kernels = map.kernels;
    for (std::size_t i = n_old; i < n; ++i) {
      const int m = node_marker[i];
      st.vertex[std::size_t(m)] = candidates_[std::size_t(map.candidate[i])];
      PlacedMarker placed;
      placed.name = set_.marker(m);
      placed.vertex = st.vertex[std::size_t(m)];
      placed.prior_vertex = st.prior[std::size_t(m)];
      placed.step = int(k) + 1;
      placed.position = V_.row(placed.vertex);
      out.markers.push_back(placed);
      report.markers.push_back(placed.name);
    }
    report.seconds = seconds_since(t_step);
    if (options_.progress) {
      char line[160];
      std::snprintf(line, sizeof line,
                    "step %zu/%zu: %zu markers, %zu edges, %.1f%% of states kept, %.2f s", k + 1,
                    steps.size(), step.size(), report.edges,
                    100.0 * double(report.states_kept) /
                        double(std::max<std::size_t>(1, report.states_total)),
                    report.seconds);
      options_.progress(line);
    }
    out.steps.push_back(std::move(report));
  }
  out.seconds = seconds_since(t_start);
  return out;
}

}  // namespace registration
