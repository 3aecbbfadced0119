// The body-fit method (bodyfit.hpp): the paper's answer, the body model fitted three times
// (body_model.hpp), exact max-product around the mean of the fits, and the confidence.

#include "registration/bodyfit.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "articulated/segment_fit.hpp"
#include "body_model.hpp"
#include "hip_centre.hpp"
#include "mrf/map_solver.hpp"
#include "mrf/segment_tree.hpp"
#include "pgm/error.hpp"

namespace registration {
namespace {

using Vec = Eigen::Vector3d;

// The confidence is a Gaussian in what makes a placement doubtful, each term over the scale at
// which it starts to (chosen on the development half of the subjects suite, subjects.hpp): the
// marker's misfit to the skin and its segments' joint gaps (metres), how far the answer lies from
// where the fit started it (a prior's answer or the mesh's proposed place: the fit moved it
// against what the template says) and how far the looser or stiffer fit puts the marker
// (metres), and how many segments it hangs below the root (a hand rests on every fit above it).
struct ConfidenceScales {
  double residual, joint_gap, moved, instability, depth;
};
constexpr ConfidenceScales kConfidence{0.005, 0.006, 0.005, 0.08, 8.0};

// The frame's markers as the fit's slots (in the paper's order), each segment's members, and
// each segment's joints with its parent: the markers they share, else the marker set's joint
// point, else for a thigh the hip centre.
struct FitProblem {
  detail::BodyFitInput in;
  std::vector<int> slot_of_marker;
  std::vector<int> depth;  // per slot: segments from the root to its deepest segment
};

FitProblem fit_problem(const CandidateSurface& surface, const MarkerSet& set,
                       const FirstStepPriors& priors, const FirstStepPriors& places,
                       const MarkerFrame& frame, const Registration& paper,
                       const std::vector<std::string>& holding) {
  FitProblem p;
  detail::BodyFitInput& in = p.in;
  in.surface = &surface;
  in.segments = &set.segments();
  in.scale = paper.scale;
  p.slot_of_marker.assign(set.size(), -1);
  std::vector<const Vec*> position(set.size(), nullptr);
  in.z.reserve(paper.markers.size());
  for (const PlacedMarker& m : paper.markers) {
    const int mi = set.find(m.name);
    p.slot_of_marker[std::size_t(mi)] = int(in.z.size());
    in.z.push_back(frame.positions.col(frame.find(m.name)));
    const auto place = places.find(mi);
    const bool from_mesh = place != places.end() && !priors.count(mi);
    in.start.push_back(surface.state_of(from_mesh ? place->second : m.vertex));
    const bool holds =
        holding.empty() || std::find(holding.begin(), holding.end(), m.name) != holding.end();
    in.trusted_start.push_back((priors.count(mi) || from_mesh) && holds ? 1 : 0);
  }
  for (std::size_t m = 0; m < set.size(); ++m)
    if (p.slot_of_marker[m] >= 0) position[m] = &in.z[std::size_t(p.slot_of_marker[m])];
  const auto z_of = [&](const char* name) -> const Vec* {
    const int m = set.find(name);
    return m >= 0 ? position[std::size_t(m)] : nullptr;
  };
  // The chest's front direction, from its back markers to its front ones.
  const auto mean_of = [&](const char* a, const char* b) -> std::optional<Vec> {
    const Vec *p = z_of(a), *q = z_of(b);
    if (p && q) return 0.5 * (*p + *q);
    if (p || q) return p ? *p : *q;
    return std::nullopt;
  };
  const auto chest_back = mean_of("C7", "T10"), chest_fore = mean_of("CLAV", "STRN");
  const std::optional<Vec> chest_front =
      chest_back && chest_fore ? std::optional<Vec>(*chest_fore - *chest_back) : std::nullopt;
  const auto& segments = set.segments();
  in.members.resize(segments.size());
  p.depth.assign(in.z.size(), 0);
  for (std::size_t g = 0; g < segments.size(); ++g) {
    int depth = 0;
    for (int s = int(g); s >= 0; s = segments[std::size_t(s)].parent) ++depth;
    for (int m : segments[g].markers)
      if (const int k = p.slot_of_marker[std::size_t(m)]; k >= 0) {
        in.members[g].push_back(k);
        p.depth[std::size_t(k)] = std::max(p.depth[std::size_t(k)], depth);
      }
    const int parent = segments[g].parent;
    if (parent < 0) continue;
    const auto& pm = segments[std::size_t(parent)].markers;
    const std::size_t before = in.joints.size();
    for (int m : segments[g].markers)
      if (position[std::size_t(m)] && std::find(pm.begin(), pm.end(), m) != pm.end())
        in.joints.push_back({int(g), parent, *position[std::size_t(m)], 1.0});
    if (in.joints.size() > before) continue;
    if (const auto j = detail::stand_in_joint(set, g, position, surface.height() / paper.scale)) {
      in.joints.push_back({int(g), parent, j->point, j->weight});
    } else if (segments[g].name.ends_with("thigh")) {
      if (const auto hip = detail::hip_from_waist(
              z_of("LFWT"), z_of("RFWT"), z_of("LBWT"), z_of("RBWT"),
              segments[g].name.starts_with("left"), chest_front ? &*chest_front : nullptr))
        in.joints.push_back({int(g), parent, *hip, 1.0});
    }
  }
  return p;
}

// Exact max-product around `centre` (per slot), with the distances between the centres of
// markers that share a segment, on their minimum spanning tree (by frame distances, from the
// marker set's root marker).
detail::MapSolution solve_around(const CandidateSurface& surface, const Eigen::MatrixX3d& points,
                                 const MarkerSet& set, const FitProblem& p,
                                 const std::vector<Vec>& centre, double sigma, double delta,
                                 pgm::MessageKernel kernel) {
  const std::size_t n = centre.size();
  const pgm::SpanningTree tree = detail::segment_tree(set, p.in.members, p.in.z, p.slot_of_marker);
  std::vector<detail::MapNode> nodes(n);
  for (std::size_t k = 0; k < n; ++k) {
    nodes[k].centre = centre[k];
    nodes[k].start = surface.state_of(surface.nearest(centre[k]));
  }
  std::vector<detail::MapEdge> edges;
  for (const auto& [u, v] : tree.edges)
    edges.push_back({u, v, (centre[std::size_t(u)] - centre[std::size_t(v)]).norm()});
  return detail::solve_map(points, nodes, edges, sigma, delta, kernel);
}

}  // namespace

void validate(const BodyFitOptions& options) {
  const auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  if (!(options.marker_offset >= 0.0 && options.marker_offset <= 0.05))
    throw pgm::Error("body fit: the marker offset must be 0-0.05 m");
  if (!positive(options.fit_sigma_frac) || !positive(options.fit_delta_frac))
    throw pgm::Error("body fit: sigma and delta fractions must be positive and finite");
  if (!(options.start_pull >= 0.0 && options.start_pull <= 1.0))
    throw pgm::Error("body fit: the start pull must be 0-1");
}

Registration register_bodyfit(const CandidateSurface& surface, const MarkerSet& set,
                              const FirstStepPriors& priors, const MarkerFrame& frame,
                              const PaperOptions& start, const BodyFitOptions& options,
                              const FirstStepPriors& places, const Progress& progress) {
  for (const std::string& name : options.holding_priors)
    if (set.find(name) < 0)
      throw pgm::Error("body fit: holding prior \"" + name + "\" is not a marker of the set");
  const auto t_start = std::chrono::steady_clock::now();
  const auto seconds_since = [](std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  Registration result = register_paper(surface, set, priors, frame, nullptr, start, progress);
  result.method = Method::BodyFit;
  if (set.segments().empty() || result.markers.size() < 3) {
    result.seconds = seconds_since(t_start);
    return result;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const FitProblem p =
      fit_problem(surface, set, priors, places, frame, result, options.holding_priors);
  // The main fit, a looser and a stiffer one: the answer is centred on the mean of the main and
  // the stiffer fit (less sensitive to the weights than either; the looser fit, which sets
  // limbs freer of their parents, is furthest off on the development half: 27.8 mm alone, the
  // stiffer 18.4), and where the three disagree the markers do not pin it.
  detail::BodyModelWeights weights, looser, stiffer;
  weights.marker_offset = looser.marker_offset = stiffer.marker_offset = options.marker_offset;
  looser.prior_pull *= 0.33;
  looser.pose_weight *= 0.5;
  stiffer.prior_pull *= 3.0;
  stiffer.pose_weight *= 2.0;
  stiffer.turn_search_above *= 0.5;
  const detail::BodyFit fit = detail::fit_body(p.in, weights),
                        loose = detail::fit_body(p.in, looser),
                        stiff = detail::fit_body(p.in, stiffer);
  const std::size_t n = p.in.z.size();
  std::vector<Vec> centre(n);
  const Eigen::MatrixX3d Q = surface.positions() + fit.offset * surface.normals();
  // A marker the fit was held at (a prior's answer, a place) is sought round a point moved from
  // the fit towards that start: the product of the fit's Gaussian and a wider one at the start,
  // which decides between neighbouring vertices the fit finds about as near.
  for (std::size_t k = 0; k < n; ++k) {
    centre[k] = 0.5 * (fit.y[k] + stiff.y[k]);
    if (p.in.trusted_start[k] && p.in.start[k] >= 0)
      centre[k] += options.start_pull * (Q.row(p.in.start[k]).transpose() - centre[k]);
  }
  const double height = surface.height();
  const detail::MapSolution map =
      solve_around(surface, Q, set, p, centre, options.fit_sigma_frac * height,
                   options.fit_delta_frac * height, start.kernel);

  for (std::size_t k = 0; k < n; ++k) {
    PlacedMarker& m = result.markers[k];
    const Vec start_position = surface.positions().row(p.in.start[k]).transpose();
    m.vertex = surface.vertex_of(map.candidate[k]);
    m.position = surface.position(m.vertex).transpose();
    m.fit_residual = (Q.row(map.candidate[k]).transpose() - centre[k]).norm();
    m.fitted = centre[k];
    const double instability =
        std::max((loose.y[k] - fit.y[k]).norm(), (stiff.y[k] - fit.y[k]).norm());
    const double doubt[] = {
        fit.residual[k] / kConfidence.residual, fit.joint_gap[k] / kConfidence.joint_gap,
        (m.position - start_position).norm() / kConfidence.moved,
        instability / kConfidence.instability, double(p.depth[k]) / kConfidence.depth};
    double sum = 0.0;
    for (double d : doubt) sum += d * d;
    m.confidence = std::exp(-0.5 * sum);
  }
  result.fit_iterations = fit.iterations;
  result.fit_seconds = seconds_since(t0);
  result.seconds = seconds_since(t_start);
  if (progress)
    progress("body fit: marker offset " + std::to_string(1000.0 * fit.offset) + " mm, " +
             std::to_string(result.fit_seconds) + " s");
  return result;
}

}  // namespace registration
