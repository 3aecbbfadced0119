// The body-fit method (registrar.hpp): the paper's answer, then the template's segments fitted
// to the frame as one articulated, proportioned body (body_model.hpp), then exact max-product
// around where the fitted body puts each marker.

#include <chrono>
#include <cmath>

#include "body_model.hpp"
#include "map_solver.hpp"
#include "pgm/build.hpp"
#include "registration/registrar.hpp"
#include "segment_fit.hpp"

namespace registration {
namespace {

// The hip joint centres from the waist markers (Harrington 2007, pelvis width only; PW the
// distance between the front waist markers, taken as the ASIS): from their midpoint,
// -0.138 PW - 10.4 mm forwards, -0.305 PW - 10.9 mm up, +-(0.33 PW + 7.3 mm) sideways. `back`:
// the mean of the back waist markers there are (at least one), for the front direction.
std::optional<Eigen::Vector3d> hip_centre(const Eigen::Vector3d& lfwt, const Eigen::Vector3d& rfwt,
                                          const Eigen::Vector3d& back, bool left,
                                          double metres_per_mm) {
  const Eigen::Vector3d mid = 0.5 * (lfwt + rfwt);
  const double pw = (lfwt - rfwt).norm() / metres_per_mm;
  if (!(pw > 0.0)) return std::nullopt;
  const Eigen::Vector3d lateral = (lfwt - rfwt).normalized();
  Eigen::Vector3d front = mid - back;
  front -= front.dot(lateral) * lateral;
  if (front.norm() < 1e-9) return std::nullopt;
  front.normalize();
  const Eigen::Vector3d up = front.cross(lateral);
  const double x = -0.138 * pw - 10.4, y = -0.305 * pw - 10.9, z = 0.33 * pw + 7.3;
  return mid + metres_per_mm * (x * front + y * up + (left ? z : -z) * lateral);
}

// The scales of the confidence's terms (metres, and segments for the depth).
struct ConfidenceScales {
  double residual, joint_gap, moved, instability, depth;
};
constexpr ConfidenceScales kConfidence{0.003, 0.003, 0.04, 0.02, 4.0};

}  // namespace

void Registrar::fit_subject(const MarkerFrame& frame, Registration& result) const {
  const auto& segments = set_.segments();
  if (segments.empty() || result.markers.size() < 3) return;
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n = result.markers.size();
  detail::BodyFitInput in;
  std::vector<int> slot_of_marker(set_.size(), -1);
  for (std::size_t k = 0; k < n; ++k) {
    const PlacedMarker& m = result.markers[k];
    const int mi = set_.find(m.name);
    slot_of_marker[std::size_t(mi)] = int(k);
    in.z.push_back(frame.positions.col(frame.find(m.name)));
    in.start.push_back(state_of_vertex_[std::size_t(m.vertex)]);
    in.trusted_start.push_back(priors_.count(mi) ? 1 : 0);
  }
  in.surface = &P_;
  in.normals = &N_;
  TriMesh rows;
  rows.V = P_;
  std::vector<int> all(std::size_t(P_.rows()));
  for (std::size_t s = 0; s < all.size(); ++s) all[s] = int(s);
  const VertexIndex nearest(rows, all);
  in.nearest = &nearest;
  in.segments = &segments;
  in.scale = result.scale;
  in.members.resize(segments.size());
  std::vector<const Eigen::Vector3d*> position(set_.size(), nullptr);
  for (std::size_t m = 0; m < set_.size(); ++m)
    if (slot_of_marker[m] >= 0) position[m] = &in.z[std::size_t(slot_of_marker[m])];
  const auto z_of = [&](const char* name) -> const Eigen::Vector3d* {
    const int m = set_.find(name);
    return m >= 0 ? position[std::size_t(m)] : nullptr;
  };
  const double frame_height = height_ / result.scale;
  for (std::size_t g = 0; g < segments.size(); ++g) {
    for (int m : segments[g].markers)
      if (slot_of_marker[std::size_t(m)] >= 0)
        in.members[g].push_back(slot_of_marker[std::size_t(m)]);
    const int p = segments[g].parent;
    if (p < 0) continue;
    std::size_t shared = 0;
    for (int m : segments[g].markers) {
      const auto& pm = segments[std::size_t(p)].markers;
      if (position[std::size_t(m)] && std::find(pm.begin(), pm.end(), m) != pm.end()) {
        in.joints.push_back({int(g), p, *position[std::size_t(m)], 1.0});
        ++shared;
      }
    }
    if (shared) continue;
    if (segments[g].joint) {
      if (const auto j = detail::joint_point(*segments[g].joint, position, frame_height))
        in.joints.push_back({int(g), p, j->point, j->weight});
    } else if (segments[g].name.ends_with("thigh") && z_of("LFWT") && z_of("RFWT") &&
               (z_of("LBWT") || z_of("RBWT"))) {
      const bool left = segments[g].name.starts_with("left");
      const Eigen::Vector3d back = z_of("LBWT") && z_of("RBWT")
                                       ? Eigen::Vector3d(0.5 * (*z_of("LBWT") + *z_of("RBWT")))
                                       : *(z_of("LBWT") ? z_of("LBWT") : z_of("RBWT"));
      if (const auto hip = hip_centre(*z_of("LFWT"), *z_of("RFWT"), back, left, 0.001))
        in.joints.push_back({int(g), p, *hip, 1.0});
    }
  }
  detail::BodyFitOptions fit_options;
  fit_options.marker_offset = options_.marker_offset;
  const detail::BodyFit fit = detail::fit_body(in, fit_options);
  std::vector<int> depth(n, 0);  // per slot: segments from the root to its deepest segment
  for (std::size_t g = 0; g < segments.size(); ++g) {
    int d = 0;
    for (int p = int(g); p >= 0; p = segments[std::size_t(p)].parent) ++d;
    for (int k : in.members[g]) depth[std::size_t(k)] = std::max(depth[std::size_t(k)], d);
  }
  // Two more fits, looser and stiffer: the answer is centred on the mean of the three (less
  // sensitive to the weights than any one), and where they disagree the markers do not pin the
  // answer (confidence, below).
  detail::BodyFitOptions looser = fit_options, stiffer = fit_options;
  looser.prior_pull *= 0.33;
  looser.pose_weight *= 0.5;
  stiffer.prior_pull *= 3.0;
  stiffer.pose_weight *= 2.0;
  stiffer.turn_search_above *= 0.5;
  const detail::BodyFit loose_fit = detail::fit_body(in, looser),
                        stiff_fit = detail::fit_body(in, stiffer);

  // The answer: exact max-product around the fitted body's marker points, with the distances
  // the fitted body gives between markers that share a segment, on their minimum spanning tree.
  const Eigen::MatrixX3d Q = P_ + fit.offset * N_;
  std::vector<pgm::WeightedEdge> graph;
  for (const auto& slots : in.members)
    for (std::size_t a = 0; a < slots.size(); ++a)
      for (std::size_t b = a + 1; b < slots.size(); ++b)
        graph.push_back({slots[a], slots[b],
                         (in.z[std::size_t(slots[a])] - in.z[std::size_t(slots[b])]).norm()});
  const int root = set_.root_marker() >= 0 ? slot_of_marker[std::size_t(set_.root_marker())] : -1;
  const pgm::SpanningTree tree = pgm::minimum_spanning_tree(int(n), graph, std::max(root, 0));
  std::vector<detail::MapNode> nodes(n);
  for (std::size_t k = 0; k < n; ++k) {
    nodes[k].centre = (fit.y[k] + loose_fit.y[k] + stiff_fit.y[k]) / 3.0;
    nodes[k].start = nearest.nearest(fit.y[k]);
  }
  std::vector<detail::MapEdge> edges;
  for (const auto& [u, v] : tree.edges)
    edges.push_back({u, v, (fit.y[std::size_t(u)] - fit.y[std::size_t(v)]).norm()});
  const double sigma = options_.fit_sigma_frac * height_, delta = options_.fit_delta_frac * height_;
  const detail::MapSolution map = detail::solve_map(Q, nodes, edges, sigma, delta, options_.kernel);

  // Confidence: a Gaussian in what makes a placement doubtful, each over the scale at which it
  // starts to (chosen on the development half of the subjects suite, subjects.hpp): the marker's
  // misfit to the skin and its segments' joint gaps, how far the answer moved from the paper's,
  // how far the looser or stiffer fit puts the marker, and how many segments it hangs below the
  // root (a hand rests on every fit above it).
  for (std::size_t k = 0; k < n; ++k) {
    PlacedMarker& m = result.markers[k];
    const Eigen::Vector3d paper_position = V_.row(m.vertex);
    m.vertex = candidates_[std::size_t(map.candidate[k])];
    m.position = V_.row(m.vertex);
    m.fit_residual = (Q.row(map.candidate[k]).transpose() - fit.y[k]).norm();
    const double instability =
        std::max((loose_fit.y[k] - fit.y[k]).norm(), (stiff_fit.y[k] - fit.y[k]).norm());
    const double doubt[] = {
        fit.residual[k] / kConfidence.residual, fit.joint_gap[k] / kConfidence.joint_gap,
        (m.position - paper_position).norm() / kConfidence.moved,
        instability / kConfidence.instability, double(depth[k]) / kConfidence.depth};
    double sum = 0.0;
    for (double d : doubt) sum += d * d;
    m.confidence = std::exp(-0.5 * sum);
  }
  result.fit_iterations = fit.iterations;
  result.fit_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (options_.progress)
    options_.progress("body fit: " + std::to_string(fit.iterations) + " iterations, offset " +
                      std::to_string(1000.0 * fit.offset) + " mm, " +
                      std::to_string(result.fit_seconds) + " s");
}

}  // namespace registration
