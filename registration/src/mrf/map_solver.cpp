#include "mrf/map_solver.hpp"

#include <cmath>
#include <memory>

#include "pgm/error.hpp"
#include "pgm/evidence.hpp"
#include "pgm/infer/tree_bp.hpp"
#include "pgm/potentials.hpp"

namespace registration::detail {

namespace {

double path_length(const Eigen::MatrixX3d& P, const MapEdge& e, int i, int j) {
  if (e.straight) return (P.row(i) - P.row(j)).norm();
  return (P.row(i).transpose() - e.first).norm() + e.inner + (e.last - P.row(j).transpose()).norm();
}

double log_psi(const Eigen::MatrixX3d& P, const MapEdge& e, int i, int j, double delta) {
  return pgm::GaussianProfile{e.a, delta}(path_length(P, e, i, j));
}

// Each free node's unary (eq. 1) normalised to a maximum of 0, and a feasible assignment: its
// start, or else its best state; a fixed node's state.
struct Unaries {
  std::vector<std::vector<double>> unary;
  std::vector<int> start;
};

Unaries normalised_unaries(const Eigen::MatrixX3d& P, const std::vector<MapNode>& nodes,
                           double sigma) {
  const auto nc = int(P.rows());
  const std::size_t n = nodes.size();
  const double two_sigma2 = 2.0 * sigma * sigma;
  Unaries out{std::vector<std::vector<double>>(n), std::vector<int>(n)};
  for (std::size_t k = 0; k < n; ++k) {
    if (nodes[k].fixed >= 0) {
      out.start[k] = nodes[k].fixed;
      continue;
    }
    std::vector<double>& unary = out.unary[k];
    unary.resize(std::size_t(nc));
    double best = -INFINITY;
    int arg = 0;
    for (int s = 0; s < nc; ++s) {
      unary[std::size_t(s)] = -(P.row(s).transpose() - nodes[k].centre).squaredNorm() / two_sigma2;
      if (unary[std::size_t(s)] > best) best = unary[std::size_t(s)], arg = s;
    }
    for (double& u : unary) u -= best;
    out.start[k] = nodes[k].start >= 0 ? nodes[k].start : arg;
  }
  return out;
}

// The candidates each node keeps: those whose unary is at least the feasible assignment's
// score, less a relative margin so that rounding in the bound never drops the optimum's state
// (a fixed node keeps its one). Counts the free nodes' states into `out`.
std::vector<std::vector<int>> kept_states(const Eigen::MatrixX3d& P,
                                          const std::vector<MapNode>& nodes,
                                          const std::vector<MapEdge>& edges, const Unaries& u,
                                          double delta, MapSolution& out) {
  const auto nc = int(P.rows());
  const std::size_t n = nodes.size();
  double lower = 0.0;
  for (std::size_t k = 0; k < n; ++k)
    if (nodes[k].fixed < 0) lower += u.unary[k][std::size_t(u.start[k])];
  for (const MapEdge& e : edges)
    lower += log_psi(P, e, u.start[std::size_t(e.u)], u.start[std::size_t(e.v)], delta);
  lower -= 1e-9 * (1.0 + std::abs(lower));
  std::vector<std::vector<int>> keep(n);
  for (std::size_t k = 0; k < n; ++k) {
    if (nodes[k].fixed >= 0) {
      keep[k] = {nodes[k].fixed};
      continue;
    }
    for (int s = 0; s < nc; ++s)
      if (u.unary[k][std::size_t(s)] >= lower) keep[k].push_back(s);
    out.states_kept += keep[k].size();
    out.states_total += std::size_t(nc);
  }
  return keep;
}

// Eq. 2 between the kept candidates of an edge's ends.
std::shared_ptr<const pgm::PairwisePotential> edge_potential(const Eigen::MatrixX3d& P,
                                                             const MapEdge& e,
                                                             const std::vector<int>& ru,
                                                             const std::vector<int>& cv,
                                                             double delta) {
  const pgm::GaussianProfile profile{e.a, delta};
  if (e.straight) {
    const auto points_of = [&](const std::vector<int>& idx) {
      std::vector<pgm::DistancePotential::Point> p(idx.size());
      for (std::size_t s = 0; s < idx.size(); ++s)
        p[s] = {P(idx[s], 0), P(idx[s], 1), P(idx[s], 2)};
      return p;
    };
    return std::make_shared<pgm::DistancePotential>(points_of(ru), points_of(cv), profile);
  }
  std::vector<double> g(ru.size()), h(cv.size());
  for (std::size_t s = 0; s < ru.size(); ++s) g[s] = (P.row(ru[s]).transpose() - e.first).norm();
  for (std::size_t s = 0; s < cv.size(); ++s)
    h[s] = (e.last - P.row(cv[s]).transpose()).norm() + e.inner;
  return std::make_shared<pgm::SeparablePotential>(std::move(g), std::move(h), profile);
}

}  // namespace

MapSolution solve_map(const Eigen::MatrixX3d& P, const std::vector<MapNode>& nodes,
                      const std::vector<MapEdge>& edges, double sigma, double delta,
                      pgm::MessageKernel kernel) {
  const std::size_t n = nodes.size();
  if (P.rows() < 1 || !(sigma > 0.0) || !(delta > 0.0)) throw pgm::Error("solve_map: bad problem");
  const Unaries u = normalised_unaries(P, nodes, sigma);
  MapSolution out;
  const std::vector<std::vector<int>> keep = kept_states(P, nodes, edges, u, delta, out);

  std::vector<int> cards(n);
  for (std::size_t k = 0; k < n; ++k) cards[k] = int(keep[k].size());
  pgm::PairwiseMRF mrf(cards);
  pgm::Evidence evidence;
  for (std::size_t k = 0; k < n; ++k) {
    if (nodes[k].fixed >= 0) {
      evidence.observe(int(k), 0);
      continue;
    }
    std::vector<double> unary(keep[k].size());
    for (std::size_t s = 0; s < keep[k].size(); ++s) unary[s] = u.unary[k][std::size_t(keep[k][s])];
    mrf.set_unary(int(k), std::move(unary));
  }
  for (const MapEdge& e : edges)
    mrf.add_edge(e.u, e.v,
                 edge_potential(P, e, keep[std::size_t(e.u)], keep[std::size_t(e.v)], delta));
  pgm::TreeBPOptions bp;
  bp.messages.kernel = kernel;
  bp.map_only = true;  // only the assignment is wanted: no distribute pass
  const pgm::InferenceResult map = pgm::tree_bp(mrf, evidence, pgm::Semiring::Max, bp);
  out.candidate.resize(n);
  for (std::size_t k = 0; k < n; ++k) out.candidate[k] = keep[k][std::size_t(map.map[k])];
  out.kernels = map.kernels;
  return out;
}

}  // namespace registration::detail
