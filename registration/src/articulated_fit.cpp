// The articulated method (registrar.hpp): the paper's answer refined by alternating a rigid fit
// of each marker-set segment with exact max-product over the markers.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "map_solver.hpp"
#include "pgm/build.hpp"
#include "registration/mesh.hpp"
#include "registration/prior.hpp"
#include "registration/registrar.hpp"

namespace registration {

void Registrar::refine(const MarkerFrame& frame, const std::vector<Eigen::Matrix3d>* rotations,
                       Registration& result) const {
  if (set_.segments().empty() || result.markers.size() < 3) return;
  const auto t0 = std::chrono::steady_clock::now();
  // The placed markers (in result order), their frame positions and current candidates.
  const std::size_t n = result.markers.size();
  std::vector<int> slot_of_marker(set_.size(), -1), cand(n);
  std::vector<Eigen::Vector3d> z(n);
  for (std::size_t k = 0; k < n; ++k) {
    const PlacedMarker& m = result.markers[k];
    slot_of_marker[std::size_t(set_.find(m.name))] = int(k);
    z[k] = frame.positions.col(frame.find(m.name));
    cand[k] = state_of_vertex_[std::size_t(m.vertex)];
  }
  std::vector<std::vector<int>> members;  // the segments' placed markers
  for (const SegmentDef& seg : set_.segments()) {
    std::vector<int> slots;
    for (int m : seg.markers)
      if (slot_of_marker[std::size_t(m)] >= 0) slots.push_back(slot_of_marker[std::size_t(m)]);
    members.push_back(std::move(slots));
  }

  // The MRF's tree: markers that share a segment, shortest (most rigid) distances first, Prim
  // from the root marker.
  std::vector<pgm::WeightedEdge> graph;
  for (const auto& slots : members)
    for (std::size_t a = 0; a < slots.size(); ++a)
      for (std::size_t b = a + 1; b < slots.size(); ++b)
        graph.push_back(
            {slots[a], slots[b], (z[std::size_t(slots[a])] - z[std::size_t(slots[b])]).norm()});
  const int root = set_.root_marker() >= 0 ? slot_of_marker[std::size_t(set_.root_marker())] : -1;
  const pgm::SpanningTree tree = pgm::minimum_spanning_tree(int(n), graph, std::max(root, 0));

  // Markers sit off the skin along the normal: candidates are the vertices moved out as far.
  const double scale = result.scale;
  const Eigen::MatrixX3d Q = P_ + (scale * options_.marker_offset) * N_;
  const auto q = [&](std::size_t k) -> Eigen::Vector3d { return Q.row(cand[k]); };
  const double sigma = options_.fit_sigma_frac * height_, delta = options_.fit_delta_frac * height_;

  // Coarse to fine: rigid ICP of the trunk onto the offset surface, then of each segment, each
  // level starting from the last. The trunk's many markers cannot slide along the skin the way
  // one segment's few can, so that level corrects rough priors; the segments follow the pose.
  TriMesh offset_points;
  offset_points.V = Q;
  std::vector<int> all(std::size_t(Q.rows()));
  for (std::size_t s = 0; s < all.size(); ++s) all[s] = int(s);
  const VertexIndex nearest_offset(offset_points, all);
  std::optional<Eigen::Matrix3d> skeleton_to_frame;
  // A segment's rotation (template -> frame): its bone's when known, else fitted.
  const auto segment_rotation = [&](int seg, const Eigen::Matrix3Xd& xs,
                                    const Eigen::Matrix3Xd& zs) -> std::optional<Eigen::Matrix3d> {
    if (seg >= 0 && skeleton_to_frame && set_.segments()[std::size_t(seg)].part >= 0)
      return Eigen::Matrix3d(*skeleton_to_frame *
                             (*rotations)[std::size_t(set_.segments()[std::size_t(seg)].part)]);
    return fit_rotation(xs, zs);
  };
  {
    // The trunk: the parts that move together in every pose (pelvis, torso, back, head).
    std::vector<std::vector<int>> trunk(1);
    const auto& tp = set_.trunk_parts();
    for (std::size_t k = 0; k < n; ++k)
      if (std::find(tp.begin(), tp.end(), set_.part_of(set_.find(result.markers[k].name))) !=
          tp.end())
        trunk[0].push_back(int(k));
    for (const auto* level : {&trunk, &members}) {
      std::vector<int> next = cand;
      for (std::size_t g = 0; g < level->size(); ++g) {
        const auto& slots = (*level)[g];
        const int seg = level == &members ? int(g) : -1;
        if (slots.size() < 3) continue;
        std::vector<int> target(slots.size());
        for (std::size_t a = 0; a < slots.size(); ++a) target[a] = cand[std::size_t(slots[a])];
        double rms = INFINITY;
        for (int it = 0; it < 30; ++it) {
          Eigen::Matrix3Xd xs(3, Eigen::Index(slots.size())), zs(3, Eigen::Index(slots.size()));
          for (std::size_t a = 0; a < slots.size(); ++a) {
            xs.col(Eigen::Index(a)) = Q.row(target[a]).transpose();
            zs.col(Eigen::Index(a)) = z[std::size_t(slots[a])];
          }
          const auto rot = segment_rotation(seg, xs, zs);
          if (!rot) break;
          const Eigen::Vector3d xc = xs.rowwise().mean(), zc = zs.rowwise().mean();
          bool moved = false;
          double squared = 0.0;
          for (std::size_t a = 0; a < slots.size(); ++a) {
            const Eigen::Vector3d mapped =
                xc + scale * (rot->transpose() * (z[std::size_t(slots[a])] - zc));
            const int t = nearest_offset.nearest(mapped);
            moved = moved || t != target[a];
            target[a] = t;
            squared += (Q.row(t).transpose() - mapped).squaredNorm();
          }
          rms = std::sqrt(squared / double(slots.size()));
          if (!moved) break;
        }
        // A group that does not move rigidly in this frame (a bent spine) fits badly: keep what
        // the finer levels and the paper's steps say instead.
        if (rms > options_.fit_accept_frac * height_) continue;
        for (std::size_t a = 0; a < slots.size(); ++a) next[std::size_t(slots[a])] = target[a];
      }
      cand = next;
      // With a skeleton, the root part's markers after the trunk's fit give G (skeleton axes ->
      // frame axes), and from then on a segment moved by a bone turns as the bone does: only
      // its position is fitted.
      std::vector<int> root_slots;
      for (std::size_t k = 0; k < n; ++k)
        if (set_.part_of(set_.find(result.markers[k].name)) == set_.root_part())
          root_slots.push_back(int(k));
      if (level == &trunk && rotations && root_slots.size() >= 3) {
        Eigen::Matrix3Xd xs(3, Eigen::Index(root_slots.size())),
            zs(3, Eigen::Index(root_slots.size()));
        for (std::size_t a = 0; a < root_slots.size(); ++a) {
          xs.col(Eigen::Index(a)) = q(std::size_t(root_slots[a]));
          zs.col(Eigen::Index(a)) = z[std::size_t(root_slots[a])];
        }
        if (const auto m = fit_rotation(xs, zs))
          skeleton_to_frame = *m * (*rotations)[std::size_t(set_.root_part())].transpose();
      }
    }
  }

  std::vector<Eigen::Vector3d> y(n);
  std::vector<int> fits(n, 0);  // segments whose rigid fit placed the marker, last round
  int rounds = 0;
  while (rounds < options_.max_fit_iterations) {
    ++rounds;
    // Each segment's rotation (template -> frame) and the template point of each of its markers;
    // a marker in several segments (a joint) takes their mean, one in none keeps its place.
    std::vector<Eigen::Vector3d> sum(n, Eigen::Vector3d::Zero());
    std::vector<int> count(n, 0);
    for (std::size_t g = 0; g < members.size(); ++g) {
      const auto& slots = members[g];
      if (slots.size() < 3) continue;
      Eigen::Matrix3Xd xs(3, Eigen::Index(slots.size())), zs(3, Eigen::Index(slots.size()));
      for (std::size_t a = 0; a < slots.size(); ++a) {
        xs.col(Eigen::Index(a)) = q(std::size_t(slots[a]));
        zs.col(Eigen::Index(a)) = z[std::size_t(slots[a])];
      }
      const auto rot = segment_rotation(int(g), xs, zs);
      if (!rot) continue;
      const Eigen::Vector3d xc = xs.rowwise().mean(), zc = zs.rowwise().mean();
      std::vector<Eigen::Vector3d> mapped(slots.size());
      double squared = 0.0;
      for (std::size_t a = 0; a < slots.size(); ++a) {
        mapped[a] = xc + scale * (rot->transpose() * (z[std::size_t(slots[a])] - zc));
        squared += (mapped[a] - xs.col(Eigen::Index(a))).squaredNorm();
      }
      // As above: a segment that does not fit rigidly says nothing about its markers.
      if (std::sqrt(squared / double(slots.size())) > options_.fit_accept_frac * height_) continue;
      for (std::size_t a = 0; a < slots.size(); ++a) {
        sum[std::size_t(slots[a])] += mapped[a];
        ++count[std::size_t(slots[a])];
      }
    }
    std::vector<detail::MapNode> nodes(n);
    for (std::size_t k = 0; k < n; ++k) {
      y[k] = count[k] ? Eigen::Vector3d(sum[k] / count[k]) : q(k);
      fits[k] = count[k];
      nodes[k].centre = y[k];
      nodes[k].start = cand[k];
    }
    std::vector<detail::MapEdge> edges;
    for (const auto& [u, v] : tree.edges)
      edges.push_back({u, v, scale * (z[std::size_t(u)] - z[std::size_t(v)]).norm()});
    const detail::MapSolution map =
        detail::solve_map(Q, nodes, edges, sigma, delta, options_.kernel);
    const bool changed = map.candidate != cand;
    cand = map.candidate;
    if (!changed) break;
  }

  // Confidence: how far the chosen candidate is from its fitted point, beyond what is typical
  // for this frame (the median over markers).
  std::vector<double> residual(n);
  for (std::size_t k = 0; k < n; ++k) residual[k] = (q(k) - y[k]).norm();
  std::vector<double> sorted = residual;
  std::sort(sorted.begin(), sorted.end());
  const double typical = sorted[n / 2], tau = 0.006 * height_;
  for (std::size_t k = 0; k < n; ++k) {
    PlacedMarker& m = result.markers[k];
    m.vertex = candidates_[std::size_t(cand[k])];
    m.position = V_.row(m.vertex);
    m.fit_residual = residual[k];
    const double excess = std::max(0.0, residual[k] - typical) / tau;
    // A marker no segment could fit rigidly rests on the paper's answer alone.
    m.confidence = fits[k] ? std::exp(-0.5 * excess * excess) : 0.1;
  }
  result.fit_iterations = rounds;
  result.fit_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (options_.progress)
    options_.progress("articulated fit: " + std::to_string(rounds) + " rounds, " +
                      std::to_string(result.fit_seconds) + " s");
}

}  // namespace registration
