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
  const double r = e.a - path_length(P, e, i, j);
  return -(r * r) / (2.0 * delta * delta);
}

}  // namespace

MapSolution solve_map(const Eigen::MatrixX3d& P, const std::vector<MapNode>& nodes,
                      const std::vector<MapEdge>& edges, double sigma, double delta,
                      pgm::MessageKernel kernel) {
  const auto nc = int(P.rows());
  const std::size_t n = nodes.size();
  if (nc < 1 || !(sigma > 0.0) || !(delta > 0.0)) throw pgm::Error("solve_map: bad problem");
  const double two_sigma2 = 2.0 * sigma * sigma;

  // Unaries normalised to a maximum of 0, and the feasible assignment.
  std::vector<std::vector<double>> unary(n);
  std::vector<int> start(n);
  for (std::size_t k = 0; k < n; ++k) {
    if (nodes[k].fixed >= 0) {
      start[k] = nodes[k].fixed;
      continue;
    }
    unary[k].resize(std::size_t(nc));
    double best = -INFINITY;
    int arg = 0;
    for (int s = 0; s < nc; ++s) {
      unary[k][std::size_t(s)] =
          -(P.row(s).transpose() - nodes[k].centre).squaredNorm() / two_sigma2;
      if (unary[k][std::size_t(s)] > best) best = unary[k][std::size_t(s)], arg = s;
    }
    for (double& u : unary[k]) u -= best;
    start[k] = nodes[k].start >= 0 ? nodes[k].start : arg;
  }
  double lower = 0.0;
  for (std::size_t k = 0; k < n; ++k)
    if (nodes[k].fixed < 0) lower += unary[k][std::size_t(start[k])];
  for (const MapEdge& e : edges)
    lower += log_psi(P, e, start[std::size_t(e.u)], start[std::size_t(e.v)], delta);
  // A relative margin so rounding in the bound never drops the optimum's state.
  lower -= 1e-9 * (1.0 + std::abs(lower));

  // The kept candidates of each node (a fixed node keeps its one).
  MapSolution out;
  std::vector<std::vector<int>> keep(n);
  for (std::size_t k = 0; k < n; ++k) {
    if (nodes[k].fixed >= 0) {
      keep[k] = {nodes[k].fixed};
      continue;
    }
    for (int s = 0; s < nc; ++s)
      if (unary[k][std::size_t(s)] >= lower) keep[k].push_back(s);
    out.states_kept += keep[k].size();
    out.states_total += std::size_t(nc);
  }

  std::vector<int> cards(n);
  for (std::size_t k = 0; k < n; ++k) cards[k] = int(keep[k].size());
  pgm::PairwiseMRF mrf(cards);
  pgm::Evidence evidence;
  for (std::size_t k = 0; k < n; ++k) {
    if (nodes[k].fixed >= 0) {
      evidence.observe(int(k), 0);
      continue;
    }
    std::vector<double> u(keep[k].size());
    for (std::size_t s = 0; s < keep[k].size(); ++s) u[s] = unary[k][std::size_t(keep[k][s])];
    mrf.set_unary(int(k), std::move(u));
  }
  const auto points_of = [&](const std::vector<int>& idx) {
    std::vector<pgm::DistancePotential::Point> p(idx.size());
    for (std::size_t s = 0; s < idx.size(); ++s) p[s] = {P(idx[s], 0), P(idx[s], 1), P(idx[s], 2)};
    return p;
  };
  for (const MapEdge& e : edges) {
    const auto& ru = keep[std::size_t(e.u)];
    const auto& cv = keep[std::size_t(e.v)];
    const pgm::GaussianProfile profile{e.a, delta};
    std::shared_ptr<const pgm::PairwisePotential> psi;
    if (e.straight) {
      psi = std::make_shared<pgm::DistancePotential>(points_of(ru), points_of(cv), profile);
    } else {
      std::vector<double> g(ru.size()), h(cv.size());
      for (std::size_t s = 0; s < ru.size(); ++s)
        g[s] = (P.row(ru[s]).transpose() - e.first).norm();
      for (std::size_t s = 0; s < cv.size(); ++s)
        h[s] = (e.last - P.row(cv[s]).transpose()).norm() + e.inner;
      psi = std::make_shared<pgm::SeparablePotential>(std::move(g), std::move(h), profile);
    }
    mrf.add_edge(e.u, e.v, std::move(psi));
  }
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
