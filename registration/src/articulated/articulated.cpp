// The articulated method (articulated.hpp): the paper's answer refined by fitting the marker set's
// segments to the frame as an articulated body, alternated with exact max-product.

#include "registration/articulated.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "articulated/segment_fit.hpp"
#include "fit/rigid_fit.hpp"
#include "mrf/map_solver.hpp"
#include "mrf/segment_tree.hpp"
#include "pgm/build.hpp"
#include "pgm/error.hpp"

namespace registration {

namespace {

using detail::FitSegment;
using detail::SegmentFitter;

// How a placement's confidence is scored from what would make it wrong, chosen on the generated
// demo body's ground truth (`mocapreg demo`): confidence = held * exp(-(r^2 + e^2) / 2), with
//   held = min(1, max(hold, kTrunkHold when the trunk's rigid fit placed it) / kFullHold), the
//          firmest hold among the marker's segments (SegmentFitter::Fit::hold; a waist ring that
//          may slide up or down, with no joint and no trunk fit to hold it, holds weakly);
//   r    = the worst RMS fit among its segments / (kRmsScale * height);
//   e    = its distance from its segments' map / (kResidualScale * height).
// A marker no segment could fit rests on the paper's answer alone: confidence 0.
constexpr double kTrunkHold = 0.3;
constexpr double kFullHold = 0.2;
constexpr double kRmsScale = 0.003;
constexpr double kResidualScale = 0.004;

// Rounds of the trunk's rigid ICP at most.
constexpr int kTrunkRounds = 30;

// The candidates moved out along their normals by a distance, and an index over them whose mesh
// numbering is the state.
struct OffsetSurface {
  Eigen::MatrixX3d points;
  VertexIndex index;

  OffsetSurface(const CandidateSurface& surface, double distance)
      : points(surface.positions() + distance * surface.normals()), index(index_of(points)) {}

 private:
  static VertexIndex index_of(const Eigen::MatrixX3d& points) {
    TriMesh mesh;
    mesh.V = points;
    std::vector<int> all(std::size_t(points.rows()));
    for (std::size_t s = 0; s < all.size(); ++s) all[s] = int(s);
    return VertexIndex(mesh, all);
  }
};

// The markers the paper placed, in its order (slots): their frame positions and current
// candidates (states).
struct Placed {
  std::vector<int> slot_of_marker;  // by marker index; -1 when not placed
  std::vector<Eigen::Vector3d> z;
  std::vector<int> cand;
  std::size_t size() const { return z.size(); }
};

Placed placed_markers(const CandidateSurface& surface, const MarkerSet& set,
                      const MarkerFrame& frame, const Registration& paper) {
  Placed p;
  const std::size_t n = paper.markers.size();
  p.slot_of_marker.assign(set.size(), -1);
  p.z.resize(n);
  p.cand.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const PlacedMarker& m = paper.markers[k];
    p.slot_of_marker[std::size_t(set.find(m.name))] = int(k);
    p.z[k] = frame.positions.col(frame.find(m.name));
    p.cand[k] = surface.state_of(m.vertex);
  }
  return p;
}

bool in_trunk(const MarkerSet& set, int marker) {
  const auto& tp = set.trunk_parts();
  return std::find(tp.begin(), tp.end(), set.part_of(marker)) != tp.end();
}

// The marker set's segments as the fitter sees them: their placed markers, bones and joint
// points (`height`: the body's, in frame units).
std::vector<FitSegment> fit_segments(const MarkerSet& set, const Placed& placed,
                                     const BoneRotations* bones, double height) {
  std::vector<const Eigen::Vector3d*> position(set.size(), nullptr);  // by marker index
  for (std::size_t m = 0; m < set.size(); ++m)
    if (placed.slot_of_marker[m] >= 0)
      position[m] = &placed.z[std::size_t(placed.slot_of_marker[m])];
  std::vector<FitSegment> out;
  for (const SegmentDef& def : set.segments()) {
    FitSegment seg;
    seg.parent = def.parent;
    for (int m : def.markers)
      if (placed.slot_of_marker[std::size_t(m)] >= 0)
        seg.members.push_back(placed.slot_of_marker[std::size_t(m)]);
    if (bones && !def.bone.empty())
      seg.bone = &bone_rotation(*bones, def.bone, "segment " + def.name);
    out.push_back(std::move(seg));
  }
  // Joint points after every bone is known, so that a missing bone is the first error.
  for (std::size_t g = 0; g < out.size(); ++g)
    out[g].joint = detail::stand_in_joint(set, g, position, height);
  return out;
}

// The MRF's tree (mrf/segment_tree.hpp) over the fitted segments' markers.
pgm::SpanningTree segment_tree(const MarkerSet& set, const std::vector<FitSegment>& segments,
                               const Placed& placed) {
  std::vector<std::vector<int>> members;
  for (const FitSegment& seg : segments) members.push_back(seg.members);
  return detail::segment_tree(set, members, placed.z, placed.slot_of_marker);
}

// The trunk (pelvis, torso, back, head) as one rigid body, by ICP onto the offset surface: its
// many markers cannot slide along the skin the way one segment's few can, so this corrects
// rough priors. A trunk that does not fit within `accept` (a bent spine) keeps the paper's
// candidates. Returns per slot whether the trunk's fit placed it.
std::vector<char> fit_trunk(const MarkerSet& set, const Registration& paper,
                            const detail::FitSurface& offset, double scale, double accept,
                            Placed& placed) {
  std::vector<int> slots;
  for (std::size_t k = 0; k < placed.size(); ++k)
    if (in_trunk(set, set.find(paper.markers[k].name))) slots.push_back(int(k));
  std::vector<int> target(slots.size());
  for (std::size_t a = 0; a < slots.size(); ++a) target[a] = placed.cand[std::size_t(slots[a])];
  const double rms = detail::rigid_icp(offset, placed.z, slots, scale, kTrunkRounds, target);
  std::vector<char> held(placed.size(), 0);
  if (rms <= accept)
    for (std::size_t a = 0; a < slots.size(); ++a) {
      placed.cand[std::size_t(slots[a])] = target[a];
      held[std::size_t(slots[a])] = 1;
    }
  return held;
}

// What the last round said about each slot.
struct RoundOutcome {
  std::vector<Eigen::Vector3d> y;  // the template point: the mean over its segments' maps
  std::vector<int> fits;           // segments whose map placed it
  std::vector<double> worst_rms;   // the worst fit among its segments
  std::vector<double> hold;        // the firmest hold among its segments
};

// y_k from a fit: the mean over the marker's segments' maps; a marker in none keeps its place
// `current[k]`.
RoundOutcome map_back(const SegmentFitter::Fit& fit, const std::vector<FitSegment>& segments,
                      const Placed& placed, const std::vector<Eigen::Vector3d>& current) {
  const std::size_t n = placed.size();
  std::vector<Eigen::Vector3d> sum(n, Eigen::Vector3d::Zero());
  std::vector<int> count(n, 0);
  RoundOutcome out{std::vector<Eigen::Vector3d>(n),
                   {},
                   std::vector<double>(n, 0.0),
                   std::vector<double>(n, 0.0)};
  for (std::size_t g = 0; g < segments.size(); ++g) {
    if (std::isfinite(fit.rms[g]))  // a segment the fitter could not try says nothing
      for (int k : segments[g].members) {
        out.worst_rms[std::size_t(k)] = std::max(out.worst_rms[std::size_t(k)], fit.rms[g]);
        out.hold[std::size_t(k)] = std::max(out.hold[std::size_t(k)], fit.hold[g]);
      }
    if (!fit.maps[g]) continue;
    for (int k : segments[g].members) {
      sum[std::size_t(k)] += (*fit.maps[g])(placed.z[std::size_t(k)], fit.scale);
      ++count[std::size_t(k)];
    }
  }
  for (std::size_t k = 0; k < n; ++k)
    out.y[k] = count[k] ? Eigen::Vector3d(sum[k] / count[k]) : current[k];
  out.fits = std::move(count);
  return out;
}

// The fitter's inputs and the rounds' state for one frame.
struct ArticulatedFit {
  ArticulatedFit(const CandidateSurface& surface, const MarkerSet& set, const MarkerFrame& frame,
                 const Registration& paper, const ArticulatedOptions& options,
                 pgm::MessageKernel kernel)
      : set(set),
        options(options),
        kernel(kernel),
        height(surface.height()),
        start_scale(paper.scale),
        placed(placed_markers(surface, set, frame, paper)),
        offset(surface, paper.scale * options.marker_offset),
        fit_surface{offset.points, surface.normals(), offset.index} {}
  ArticulatedFit(const ArticulatedFit&) = delete;
  ArticulatedFit& operator=(const ArticulatedFit&) = delete;

  const MarkerSet& set;
  const ArticulatedOptions& options;
  pgm::MessageKernel kernel;
  double height, start_scale;
  Placed placed;
  OffsetSurface offset;
  detail::FitSurface fit_surface;
  std::vector<char> trunk_held;

  // Rounds of fit and inference until no marker moves (after the second) or the limit; updates
  // placed.cand and `scale`, returns the rounds run and the last round's outcome.
  int rounds(const SegmentFitter& fitter, const pgm::SpanningTree& tree, double& scale,
             RoundOutcome& last) {
    const std::vector<FitSegment>& segments = fitter.segments();
    const double sigma = options.fit_sigma_frac * height, delta = options.fit_delta_frac * height;
    const std::size_t n = placed.size();
    std::vector<char> trunk_only(segments.size(), 1);
    for (std::size_t g = 0; g < segments.size(); ++g)
      for (int m : set.segments()[g].markers)
        if (!in_trunk(set, m)) trunk_only[g] = 0;
    const std::vector<char> every(segments.size(), 1);
    int rounds = 0;
    while (rounds < options.max_fit_iterations) {
      std::vector<Eigen::Vector3d> x(n);
      for (std::size_t k = 0; k < n; ++k) x[k] = offset.points.row(placed.cand[k]);
      const SegmentFitter::Fit fit = fitter.fit(x, start_scale, rounds == 0 ? trunk_only : every,
                                                options.fit_scale_range > 0.0);
      scale = fit.scale;
      ++rounds;
      last = map_back(fit, segments, placed, x);
      std::vector<detail::MapNode> nodes(n);
      for (std::size_t k = 0; k < n; ++k) {
        nodes[k].centre = last.y[k];
        nodes[k].start = placed.cand[k];
      }
      std::vector<detail::MapEdge> edges;
      for (const auto& [u, v] : tree.edges)
        edges.push_back(
            {u, v, scale * (placed.z[std::size_t(u)] - placed.z[std::size_t(v)]).norm()});
      const detail::MapSolution map =
          detail::solve_map(offset.points, nodes, edges, sigma, delta, kernel);
      const bool changed = map.candidate != placed.cand;
      placed.cand = map.candidate;
      if (!changed && rounds > 1) break;
    }
    return rounds;
  }
};

// The confidence of slot k's placement (see kTrunkHold).
double confidence(const RoundOutcome& last, bool trunk_held, std::size_t k, double residual,
                  double height) {
  const double held =
      std::min(1.0, std::max(last.hold[k], trunk_held ? kTrunkHold : 0.0) / kFullHold);
  const double r = last.worst_rms[k] / (kRmsScale * height),
               e = residual / (kResidualScale * height);
  return last.fits[k] ? held * std::exp(-0.5 * (r * r + e * e)) : 0.0;
}

}  // namespace

void validate(const ArticulatedOptions& options) {
  const auto in_range = [](double v, double lo, double hi) { return v >= lo && v <= hi; };
  if (!in_range(options.marker_offset, 0.0, 0.1) || !in_range(options.joint_weight, 0.0, 1e3) ||
      !in_range(options.fit_scale_range, 0.0, 0.5))
    throw pgm::Error(
        "marker offset (0-0.1 m), joint weight (0-1000) and scale range (0-0.5) out of range");
}

Registration register_articulated(const CandidateSurface& surface, const MarkerSet& set,
                                  const FirstStepPriors& priors, const MarkerFrame& frame,
                                  const BoneRotations* bones, const PaperOptions& start,
                                  const ArticulatedOptions& options, const Progress& progress) {
  const auto t_start = std::chrono::steady_clock::now();
  Registration result = register_paper(surface, set, priors, frame, bones, start, progress);
  result.method = Method::Articulated;
  const auto seconds_since = [](std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  if (set.segments().empty() || result.markers.size() < 3) {
    result.seconds = seconds_since(t_start);
    return result;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const double height = surface.height(), accept = options.fit_accept_frac * height;
  ArticulatedFit af(surface, set, frame, result, options, start.kernel);
  std::vector<FitSegment> segments = fit_segments(set, af.placed, bones, height / result.scale);
  const pgm::SpanningTree tree = segment_tree(set, segments, af.placed);
  af.trunk_held = fit_trunk(set, result, af.fit_surface, result.scale, accept, af.placed);

  // The articulated body: segment maps given the current candidates (segment_fit.hpp). G is
  // fitted on the trunk's segments first, as the paper's limbs may be far off, and on all of
  // them after; the scale is searched again every round (as better candidates sharpen it),
  // always around the paper's estimate so that it cannot drift away round by round.
  const SegmentFitter fitter(af.fit_surface, std::move(segments), af.placed.z,
                             {accept, options.joint_weight, options.fit_scale_range});
  double scale = result.scale;
  const std::size_t n = af.placed.size();
  RoundOutcome last{std::vector<Eigen::Vector3d>(n, Eigen::Vector3d::Zero()),
                    std::vector<int>(n, 0), std::vector<double>(n, 0.0),
                    std::vector<double>(n, 0.0)};
  const int rounds = af.rounds(fitter, tree, scale, last);

  for (std::size_t k = 0; k < n; ++k) {
    PlacedMarker& m = result.markers[k];
    m.vertex = surface.vertex_of(af.placed.cand[k]);
    m.position = surface.position(m.vertex);
    m.fit_residual = (Eigen::Vector3d(af.offset.points.row(af.placed.cand[k])) - last.y[k]).norm();
    m.fitted = last.y[k];
    m.confidence = confidence(last, af.trunk_held[k], k, m.fit_residual, height);
  }
  result.scale = scale;
  result.fit_iterations = rounds;
  result.fit_seconds = seconds_since(t0);
  if (progress)
    progress("articulated fit: " + std::to_string(rounds) + " rounds, " +
             std::to_string(result.fit_seconds) + " s");
  result.seconds = seconds_since(t_start);
  return result;
}

}  // namespace registration
