// The articulated method (registrar.hpp): the paper's answer refined by fitting the marker set's
// segments to the frame as an articulated body, alternated with exact max-product.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "articulated/segment_fit.hpp"
#include "mrf/map_solver.hpp"
#include "pgm/build.hpp"
#include "registration/mesh.hpp"
#include "registration/prior.hpp"
#include "registration/registrar.hpp"

namespace registration {
using detail::SegmentFitOptions;
using detail::SegmentFitter;
using detail::SegmentMap;

void Registrar::refine(const MarkerFrame& frame, const BoneRotations* bones,
                       Registration& result) const {
  const auto& segments = set_.segments();
  if (segments.empty() || result.markers.size() < 3) return;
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
  const std::size_t n_seg = segments.size();
  std::vector<std::vector<int>> members(n_seg);  // the segments' placed markers (slots)
  std::vector<const Eigen::Matrix3d*> seg_bone(n_seg, nullptr);
  std::vector<char> in_trunk(n_seg, 1);  // every marker of the segment is in a trunk part
  const auto& tp = set_.trunk_parts();
  for (std::size_t g = 0; g < n_seg; ++g) {
    for (int m : segments[g].markers) {
      if (slot_of_marker[std::size_t(m)] >= 0) members[g].push_back(slot_of_marker[std::size_t(m)]);
      if (std::find(tp.begin(), tp.end(), set_.part_of(m)) == tp.end()) in_trunk[g] = 0;
    }
    if (bones && !segments[g].bone.empty())
      seg_bone[g] = &bone_rotation(*bones, segments[g].bone, "segment " + segments[g].name);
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
  double scale = result.scale;  // step 1's; the fitter searches around it every round
  const Eigen::MatrixX3d Q = P_ + (scale * options_.marker_offset) * N_;
  const auto q = [&](std::size_t k) -> Eigen::Vector3d { return Q.row(cand[k]); };
  const double sigma = options_.fit_sigma_frac * height_, delta = options_.fit_delta_frac * height_;
  const double accept = options_.fit_accept_frac * height_;
  TriMesh offset_points;
  offset_points.V = Q;
  std::vector<int> all(std::size_t(Q.rows()));
  for (std::size_t s = 0; s < all.size(); ++s) all[s] = int(s);
  const VertexIndex nearest_offset(offset_points, all);

  std::vector<char> trunk_held(n, 0);  // placed by the trunk's rigid fit
  // First the trunk (pelvis, torso, back, head) as one rigid body, by ICP onto the offset
  // surface: its many markers cannot slide along the skin the way one segment's few can, so this
  // corrects rough priors. A trunk that does not fit rigidly (a bent spine) keeps the paper's.
  {
    std::vector<int> slots;
    for (std::size_t k = 0; k < n; ++k)
      if (std::find(tp.begin(), tp.end(), set_.part_of(set_.find(result.markers[k].name))) !=
          tp.end())
        slots.push_back(int(k));
    std::vector<int> target(slots.size());
    for (std::size_t a = 0; a < slots.size(); ++a) target[a] = cand[std::size_t(slots[a])];
    double rms = INFINITY;
    for (int it = 0; it < 30 && slots.size() >= 3; ++it) {
      Eigen::Matrix3Xd xs(3, Eigen::Index(slots.size())), zs(3, Eigen::Index(slots.size()));
      for (std::size_t a = 0; a < slots.size(); ++a) {
        xs.col(Eigen::Index(a)) = Q.row(target[a]).transpose();
        zs.col(Eigen::Index(a)) = z[std::size_t(slots[a])];
      }
      const auto rot = fit_rotation(xs, zs);
      if (!rot) break;
      const SegmentMap map{*rot, xs.rowwise().mean(), zs.rowwise().mean()};
      bool moved = false;
      double squared = 0.0;
      for (std::size_t a = 0; a < slots.size(); ++a) {
        const Eigen::Vector3d mapped = map(z[std::size_t(slots[a])], scale);
        const int t = nearest_offset.nearest(mapped);
        moved = moved || t != target[a];
        target[a] = t;
        squared += (Q.row(t).transpose() - mapped).squaredNorm();
      }
      rms = std::sqrt(squared / double(slots.size()));
      if (!moved) break;
    }
    if (rms <= accept)
      for (std::size_t a = 0; a < slots.size(); ++a) {
        cand[std::size_t(slots[a])] = target[a];
        trunk_held[std::size_t(slots[a])] = 1;
      }
  }

  // The articulated body: segment maps given the current candidates (segment_fit.hpp). G is
  // fitted on the trunk's segments first, as the paper's limbs may be far off, and on all of
  // them after; the scale is searched again every round (as better candidates sharpen it),
  // always around step 1's estimate so that it cannot drift away round by round.
  SegmentFitOptions fit_options;
  fit_options.accept = accept;
  fit_options.joint_weight = options_.joint_weight;
  fit_options.scale_range = options_.fit_scale_range;
  std::vector<const Eigen::Vector3d*> position(set_.size(), nullptr);  // by marker index
  for (std::size_t m = 0; m < set_.size(); ++m)
    if (slot_of_marker[m] >= 0) position[m] = &z[std::size_t(slot_of_marker[m])];
  std::vector<std::optional<detail::JointPoint>> joint_points(n_seg);
  for (std::size_t g = 0; g < n_seg; ++g)
    if (segments[g].joint)
      joint_points[g] = detail::joint_point(*segments[g].joint, position, height_ / result.scale);
  const SegmentFitter fitter(Q, N_, nearest_offset, segments, members, z, seg_bone, joint_points,
                             fit_options);
  const std::vector<char> every(n_seg, 1);

  std::vector<Eigen::Vector3d> y(n);
  std::vector<int> fits(n, 0);            // segments whose map placed the marker, last round
  std::vector<double> worst_rms(n, 0.0);  // the worst fit among the marker's segments
  std::vector<double> hold(n, 0.0);       // the firmest hold among the marker's segments
  int rounds = 0;
  while (rounds < options_.max_fit_iterations) {
    std::vector<Eigen::Vector3d> x(n);
    for (std::size_t k = 0; k < n; ++k) x[k] = q(k);
    const SegmentFitter::Fit fit =
        fitter.fit(x, result.scale, rounds == 0 ? in_trunk : every, options_.fit_scale_range > 0.0);
    const auto& maps = fit.maps;
    scale = fit.scale;
    ++rounds;
    // y_k: the template point of each marker, the mean over its segments' maps; a marker in
    // none keeps its place.
    std::vector<Eigen::Vector3d> sum(n, Eigen::Vector3d::Zero());
    std::vector<int> count(n, 0);
    std::fill(worst_rms.begin(), worst_rms.end(), 0.0);
    std::fill(hold.begin(), hold.end(), 0.0);
    for (std::size_t g = 0; g < n_seg; ++g) {
      if (std::isfinite(fit.rms[g]))  // a segment the fitter could not try says nothing
        for (int k : members[g]) {
          worst_rms[std::size_t(k)] = std::max(worst_rms[std::size_t(k)], fit.rms[g]);
          hold[std::size_t(k)] = std::max(hold[std::size_t(k)], fit.hold[g]);
        }
      if (!maps[g]) continue;
      for (int k : members[g]) {
        sum[std::size_t(k)] += (*maps[g])(z[std::size_t(k)], scale);
        ++count[std::size_t(k)];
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
    if (!changed && rounds > 1) break;
  }

  // Confidence, from what would make a placement wrong: a segment that fits the skin badly
  // (rms), a marker that ends far from its segment's map (residual), or a segment that nothing
  // holds firmly one way (hold: a waist ring that may slide up or down, with no joint and no
  // trunk fit to hold it). Its scales were set on the demo's ground truth (README).
  for (std::size_t k = 0; k < n; ++k) {
    PlacedMarker& m = result.markers[k];
    m.vertex = candidates_[std::size_t(cand[k])];
    m.position = V_.row(m.vertex);
    m.fit_residual = (q(k) - y[k]).norm();
    const double held = std::min(1.0, std::max(hold[k], trunk_held[k] ? 0.3 : 0.0) / 0.2);
    const double r = worst_rms[k] / (0.003 * height_), e = m.fit_residual / (0.004 * height_);
    // A marker no segment could fit rests on the paper's answer alone.
    m.confidence = fits[k] ? held * std::exp(-0.5 * (r * r + e * e)) : 0.0;
  }
  result.scale = scale;
  result.fit_iterations = rounds;
  result.fit_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (options_.progress)
    options_.progress("articulated fit: " + std::to_string(rounds) + " rounds, " +
                      std::to_string(result.fit_seconds) + " s");
}

}  // namespace registration
