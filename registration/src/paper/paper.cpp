// The paper's method (paper.hpp): the frame's markers in steps, each step one MRF solved exactly.

#include "registration/paper.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "mrf/map_solver.hpp"
#include "paper/frame_state.hpp"
#include "pgm/build.hpp"
#include "pgm/error.hpp"
#include "registration/body_geodesic.hpp"

namespace registration {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// One frame's registration by the paper's method: its steps, and the MRF they grow.
class PaperRun {
 public:
  PaperRun(const CandidateSurface& surface, const MarkerSet& set, const FirstStepPriors& priors,
           const BoneRotations* bones, const PaperOptions& options, const Progress& progress)
      : surface_(surface),
        set_(set),
        priors_(priors),
        options_(options),
        progress_(progress),
        st_(set, bones) {}

  Registration run(const MarkerFrame& frame);

 private:
  void read_frame(const MarkerFrame& frame);
  std::vector<std::vector<int>> plan_steps() const;
  double first_step_scale(const std::vector<int>& first) const;
  void grow_tree(std::size_t k, std::size_t n);
  std::vector<detail::MapNode> step_nodes(std::size_t n_old) const;
  std::vector<detail::MapEdge> step_edges(std::size_t n_old) const;
  StepReport place_step(std::size_t k, std::size_t n_old, const detail::MapSolution& map,
                        std::size_t edges);
  void report(const StepReport& step, std::size_t k, std::size_t steps) const;

  Eigen::Vector3d z_of(int m) const { return st_.z[std::size_t(m)]; }
  Eigen::Vector3d x_of(int m) const { return surface_.position(st_.mesh_vertex(m)); }
  bool present(int m) const { return bool(st_.present[std::size_t(m)]); }

  const CandidateSurface& surface_;
  const MarkerSet& set_;
  const FirstStepPriors& priors_;
  const PaperOptions& options_;
  const Progress& progress_;
  detail::FrameState st_;
  Registration out_;
  std::vector<int> node_marker_;  // MRF node -> marker
  pgm::SpanningTree tree_;
};

Registration PaperRun::run(const MarkerFrame& frame) {
  const auto t_start = Clock::now();
  out_.height = surface_.height();
  out_.sigma = options_.sigma_frac * surface_.height();
  out_.delta = options_.delta_frac * surface_.height();
  read_frame(frame);
  const std::vector<std::vector<int>> steps = plan_steps();
  for (int m : steps[0]) {
    st_.prior[std::size_t(m)] = priors_.at(m);
    st_.positioned.push_back(m);
  }
  st_.scale = first_step_scale(steps[0]);
  out_.scale = st_.scale;

  for (std::size_t k = 0; k < steps.size(); ++k) {
    const auto t_step = Clock::now();
    const std::vector<int>& step = steps[k];
    // O_k: priors for the first step, the rotation rule for later ones (in step order, so a
    // marker may build on one placed earlier in the same step).
    if (k > 0)
      for (int m : step) {
        st_.prior[std::size_t(m)] =
            surface_.nearest(detail::estimate_prior(surface_, set_, st_, m));
        st_.positioned.push_back(m);
      }
    const std::size_t n_old = node_marker_.size();
    node_marker_.insert(node_marker_.end(), step.begin(), step.end());
    grow_tree(k, node_marker_.size());
    const std::vector<detail::MapEdge> edges = step_edges(n_old);
    const detail::MapSolution map = detail::solve_map(
        surface_.positions(), step_nodes(n_old), edges, out_.sigma, out_.delta, options_.kernel);
    StepReport step_report = place_step(k, n_old, map, edges.size());
    step_report.seconds = seconds_since(t_step);
    report(step_report, k, steps.size());
    out_.steps.push_back(std::move(step_report));
  }
  out_.method = Method::Paper;
  out_.seconds = seconds_since(t_start);
  return std::move(out_);
}

// The marker-set markers present in the frame (the first column of a repeated name), the
// frame's names the set does not know, and the set's markers it lacks.
void PaperRun::read_frame(const MarkerFrame& frame) {
  for (std::size_t c = 0; c < frame.names.size(); ++c) {
    const int m = set_.find(frame.names[c]);
    if (m < 0) {
      out_.ignored.push_back(frame.names[c]);
      continue;
    }
    const Eigen::Vector3d p = frame.positions.col(Eigen::Index(c));
    if (st_.present[std::size_t(m)] || !frame.valid[c] || !p.allFinite()) continue;
    st_.present[std::size_t(m)] = 1;
    st_.z[std::size_t(m)] = p;
  }
  for (std::size_t m = 0; m < set_.size(); ++m)
    if (!st_.present[m]) out_.missing.push_back(set_.marker(int(m)));
}

// Steps: the present prior markers, then the marker set's steps less what is placed or absent.
std::vector<std::vector<int>> PaperRun::plan_steps() const {
  std::vector<std::vector<int>> steps(1);
  for (const auto& [m, v] : priors_)
    if (present(m)) steps[0].push_back(m);
  if (steps[0].size() < 3)
    throw pgm::Error("only " + std::to_string(steps[0].size()) +
                     " of the prior markers are present in the frame; at least three are needed");
  // Join order within the first step follows the marker set's steps (connecting markers first).
  std::vector<int> rank(set_.size(), int(set_.size()));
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
      if (present(m) && !priors_.count(m)) s.push_back(m);
    if (!s.empty()) steps.push_back(std::move(s));
  }
  return steps;
}

// Scale s from the first step's priors: the ratio of summed body-tree lengths, mesh over
// markers, over all pairs (long paths dominate, so rough priors matter little).
double PaperRun::first_step_scale(const std::vector<int>& first) const {
  const auto in_step1 = [&](int m) { return st_.prior[std::size_t(m)] >= 0; };
  const auto x = [&](int m) { return x_of(m); };
  const auto z = [&](int m) { return z_of(m); };
  double mesh_sum = 0.0, marker_sum = 0.0;
  for (std::size_t i = 0; i < first.size(); ++i)
    for (std::size_t j = i + 1; j < first.size(); ++j) {
      const BodyPath path = body_path(set_, first[i], first[j], in_step1);
      mesh_sum += path_length(path, x);
      marker_sum += path_length(path, z);
    }
  if (!(marker_sum > 0.0) || !(mesh_sum > 0.0))
    throw pgm::Error("the prior markers all sit at one point; cannot scale");
  // A person is between about half and twice the height of a human mesh (a child on an adult's
  // mesh, or the reverse). Beyond that a length unit is wrong, or the priors are, and every
  // placement would be a confident guess at the wrong size.
  const double scale = mesh_sum / marker_sum;
  if (!(scale >= 0.5 && scale <= 2.0)) {
    std::ostringstream what;
    what.precision(3);
    what << "the subject is " << 1.0 / scale << " times the mesh's size: about "
         << surface_.height() / scale << " m tall on a " << surface_.height()
         << " m mesh (from the step-1 markers against their priors); a subject half to twice "
            "the mesh's height is expected: check the mesh's length unit (--mesh-units), the "
            "trial's, and the priors";
    throw pgm::Error(what.str());
  }
  return scale;
}

// The tree over the first n nodes: Prim from CLAV over marker body-tree distances, continued
// from the last step's.
void PaperRun::grow_tree(std::size_t k, std::size_t n) {
  const auto is_present = [&](int m) { return present(m); };
  const auto z = [&](int m) { return z_of(m); };
  std::vector<double> w(n * n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      w[i * n + j] = w[j * n + i] =
          path_length(body_path(set_, node_marker_[i], node_marker_[j], is_present), z);
  if (k == 0) {
    const auto root = std::find(node_marker_.begin(), node_marker_.end(), set_.root_marker());
    tree_ = pgm::minimum_spanning_tree(
        int(n), w, root == node_marker_.end() ? 0 : int(root - node_marker_.begin()));
  } else {
    tree_ = pgm::extend_spanning_tree(tree_, int(n), w);
  }
}

// Earlier markers are evidence; this step's have eq. 1 around O_k.
std::vector<detail::MapNode> PaperRun::step_nodes(std::size_t n_old) const {
  std::vector<detail::MapNode> nodes(node_marker_.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const int m = node_marker_[i];
    if (i < n_old) {
      nodes[i].fixed = surface_.state_of(st_.vertex[std::size_t(m)]);
    } else {
      nodes[i].centre = surface_.position(st_.prior[std::size_t(m)]);
      nodes[i].start = surface_.state_of(st_.prior[std::size_t(m)]);
    }
  }
  return nodes;
}

// Eq. 2 on every tree edge that touches this step's markers; waypoints are the connecting
// markers' vertices (placed, or their O_k while in this step).
std::vector<detail::MapEdge> PaperRun::step_edges(std::size_t n_old) const {
  const auto waypoint_ok = [&](int m) { return present(m) && st_.has_position(m); };
  const auto z = [&](int m) { return z_of(m); };
  std::vector<detail::MapEdge> edges;
  for (const auto& [u, v] : tree_.edges) {
    if (std::size_t(u) < n_old && std::size_t(v) < n_old) continue;
    const BodyPath path =
        body_path(set_, node_marker_[std::size_t(u)], node_marker_[std::size_t(v)], waypoint_ok);
    detail::MapEdge e;
    e.u = u;
    e.v = v;
    e.a = st_.scale * path_length(path, z);
    e.straight = path.via.empty();
    if (!e.straight) {
      e.first = x_of(path.via.front());
      e.last = x_of(path.via.back());
      for (std::size_t q = 0; q + 1 < path.via.size(); ++q)
        e.inner += (x_of(path.via[q + 1]) - x_of(path.via[q])).norm();
    }
    edges.push_back(e);
  }
  return edges;
}

// This step's markers at the MAP's vertices, and what the step did.
StepReport PaperRun::place_step(std::size_t k, std::size_t n_old, const detail::MapSolution& map,
                                std::size_t edges) {
  StepReport report;
  report.edges = edges;
  report.states_kept = map.states_kept;
  report.states_total = map.states_total;
  report.kernels = map.kernels;
  for (std::size_t i = n_old; i < node_marker_.size(); ++i) {
    const int m = node_marker_[i];
    st_.vertex[std::size_t(m)] = surface_.vertex_of(map.candidate[i]);
    PlacedMarker placed;
    placed.name = set_.marker(m);
    placed.vertex = st_.vertex[std::size_t(m)];
    placed.prior_vertex = st_.prior[std::size_t(m)];
    placed.step = int(k) + 1;
    placed.position = surface_.position(placed.vertex);
    out_.markers.push_back(placed);
    report.markers.push_back(placed.name);
  }
  return report;
}

void PaperRun::report(const StepReport& step, std::size_t k, std::size_t steps) const {
  if (!progress_) return;
  char line[160];
  std::snprintf(
      line, sizeof line, "step %zu/%zu: %zu markers, %zu edges, %.1f%% of states kept, %.2f s",
      k + 1, steps, step.markers.size(), step.edges,
      100.0 * double(step.states_kept) / double(std::max<std::size_t>(1, step.states_total)),
      step.seconds);
  progress_(line);
}

}  // namespace

void validate(const PaperOptions& options) {
  if (!(options.delta_frac > 0.0) || !(options.sigma_frac > 0.0) ||
      !std::isfinite(options.delta_frac) || !std::isfinite(options.sigma_frac))
    throw pgm::Error("delta and sigma fractions must be positive and finite");
}

FirstStepPriors first_step_priors(const std::map<std::string, int>& priors, const MarkerSet& set,
                                  const CandidateSurface& surface, std::size_t minimum) {
  FirstStepPriors out;
  for (const auto& [name, v] : priors) {
    const int m = set.find(name);
    if (m < 0)
      throw pgm::Error("priors: unknown marker " + name + " (not in marker set " + set.name() +
                       ")");
    if (v < 0 || v >= surface.num_mesh_vertices())
      throw pgm::Error("priors: vertex " + std::to_string(v) + " of " + name +
                       " is out of range (the mesh has " +
                       std::to_string(surface.num_mesh_vertices()) + " vertices)");
    if (surface.state_of(v) < 0)
      throw pgm::Error("priors: vertex " + std::to_string(v) + " of " + name +
                       " is not a candidate vertex (outside the selected mesh groups)");
    out[m] = v;
  }
  if (out.size() < minimum)
    throw pgm::Error("priors: at least " + std::to_string(minimum) + " markers are needed, got " +
                     std::to_string(out.size()));
  return out;
}

Registration register_paper(const CandidateSurface& surface, const MarkerSet& set,
                            const FirstStepPriors& priors, const MarkerFrame& frame,
                            const BoneRotations* bones, const PaperOptions& options,
                            const Progress& progress) {
  return PaperRun(surface, set, priors, bones, options, progress).run(frame);
}

}  // namespace registration
