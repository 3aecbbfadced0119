#pragma once
// Random small models for property tests against brute force.

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "pgm/graph.hpp"
#include "pgm/infer/result.hpp"
#include "pgm/potentials.hpp"

namespace random_models {

// Log values in [-2, 2], with a share of exact zeros (-inf) when `zero_share` > 0.
inline std::vector<double> log_table(std::size_t n, std::mt19937& rng, double zero_share = 0.0) {
  std::uniform_real_distribution<double> u(-2.0, 2.0), coin(0.0, 1.0);
  std::vector<double> t(n);
  for (auto& x : t) x = coin(rng) < zero_share ? -INFINITY : u(rng);
  return t;
}

inline std::vector<int> random_cards(int n, int max_card, std::mt19937& rng) {
  std::vector<int> c(static_cast<std::size_t>(n));
  for (auto& x : c) x = 1 + int(rng() % unsigned(max_card));
  return c;
}

// A pairwise MRF on the given edges with table potentials and random unaries.
inline pgm::PairwiseMRF pairwise_on(const std::vector<int>& cards,
                                    const std::vector<std::pair<int, int>>& edges,
                                    std::mt19937& rng, double zero_share = 0.0) {
  pgm::PairwiseMRF m(cards);
  for (int v = 0; v < int(cards.size()); ++v)
    if (rng() % 3) m.set_unary(v, log_table(std::size_t(cards[std::size_t(v)]), rng));
  for (auto [u, v] : edges) {
    const int r = cards[std::size_t(u)], c = cards[std::size_t(v)];
    m.add_edge(u, v,
               std::make_shared<pgm::TablePotential>(
                   r, c, log_table(std::size_t(r * c), rng, zero_share)));
  }
  return m;
}

// Edges of a random forest on n nodes (each node joins an earlier one, or starts a new tree).
inline std::vector<std::pair<int, int>> random_forest(int n, std::mt19937& rng,
                                                      double new_tree = 0.1) {
  std::vector<std::pair<int, int>> e;
  std::uniform_real_distribution<double> coin(0.0, 1.0);
  for (int v = 1; v < n; ++v)
    if (coin(rng) >= new_tree) {
      const int p = int(rng() % unsigned(v));
      if (rng() % 2)
        e.emplace_back(p, v);
      else
        e.emplace_back(v, p);
    }
  return e;
}

// A tree-shaped factor graph with factors of arity 1 to 3 (and duplicate factors on a scope).
inline pgm::FactorGraph random_tree_factor_graph(int n, int max_card, std::mt19937& rng,
                                                 double zero_share = 0.0) {
  const auto cards = random_cards(n, max_card, rng);
  pgm::FactorGraph g(cards);
  auto var = [&](int v) { return pgm::Var{v, cards[std::size_t(v)]}; };
  int next = 1;
  while (next < n) {
    const int anchor = int(rng() % unsigned(next));
    const int extra = std::min(n - next, 1 + int(rng() % 2));
    std::vector<pgm::Var> scope{var(anchor)};
    for (int k = 0; k < extra; ++k) scope.push_back(var(next++));
    pgm::VarSet s(scope);
    g.add_factor(pgm::TableFactor(s, log_table(s.states(), rng, zero_share)));
    if (rng() % 4 == 0)
      g.add_factor(pgm::TableFactor(s, log_table(s.states(), rng)));  // same scope again
  }
  for (int v = 0; v < n; ++v)
    if (rng() % 2)
      g.add_factor(pgm::TableFactor(pgm::VarSet{var(v)},
                                    log_table(std::size_t(cards[std::size_t(v)]), rng)));
  return g;
}

// The largest difference between two results' beliefs.
inline double max_marginal_error(const pgm::InferenceResult& a, const pgm::InferenceResult& b) {
  double e = 0.0;
  for (std::size_t v = 0; v < a.beliefs.size(); ++v)
    for (std::size_t k = 0; k < a.beliefs[v].size(); ++k)
      e = std::max(e, std::abs(a.beliefs[v][k] - b.beliefs[v][k]));
  return e;
}

// A cycle of `n` variables with `states` states each, its edges distance potentials between
// random points in the unit cube, its unaries random in [unary_min, 0]; and the same model with
// every potential expanded into a dense table.
struct ComputedAndTables {
  pgm::PairwiseMRF computed, tables;
};
inline ComputedAndTables distance_cycle(int n, int states, pgm::GaussianProfile profile,
                                        double unary_min, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<pgm::DistancePotential::Point> points(static_cast<std::size_t>(states));
  for (auto& p : points) p = {u(rng), u(rng), u(rng)};
  const std::vector<int> cards(static_cast<std::size_t>(n), states);
  ComputedAndTables m{pgm::PairwiseMRF(cards), pgm::PairwiseMRF(cards)};
  for (int a = 0; a < n; ++a) {
    auto psi = std::make_shared<pgm::DistancePotential>(points, points, profile);
    std::vector<double> dense;
    for (int i = 0; i < states; ++i)
      for (int j = 0; j < states; ++j) dense.push_back(psi->log_psi(i, j));
    m.computed.add_edge(a, (a + 1) % n, psi);
    m.tables.add_edge(a, (a + 1) % n,
                      std::make_shared<pgm::TablePotential>(states, states, std::move(dense)));
  }
  for (int v = 0; v < n; ++v) {
    std::vector<double> unary(static_cast<std::size_t>(states));
    for (double& x : unary) x = unary_min * u(rng);
    m.computed.set_unary(v, unary);
    m.tables.set_unary(v, unary);
  }
  return m;
}

}  // namespace random_models
