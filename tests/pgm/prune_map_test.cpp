// Candidate pruning for MAP (TreeBPOptions::prune_for_map): the MAP must not change.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "pgm/error.hpp"
#include "pgm/infer/brute_force.hpp"
#include "pgm/infer/tree_bp.hpp"
#include "pgm/potentials.hpp"
#include "random_models.hpp"

using namespace pgm;

namespace {

// Both sides are exact double sums of a few dozen log terms.
constexpr double kTol = 1e-9;

TreeBPOptions pruning() {
  TreeBPOptions o;
  o.prune_for_map = true;
  return o;
}

}  // namespace

// Random forests with table potentials (some zeros), unaries and evidence: the pruned MAP scores
// what brute force finds, and is the unpruned run's assignment (continuous random values make
// the MAP unique).
TEST(PruneForMap, RandomForestsKeepTheBruteForceMap) {
  std::mt19937 rng(21);
  int checked = 0;
  std::size_t pruned = 0;
  for (int trial = 0; trial < 150; ++trial) {
    const int n = 2 + int(rng() % 7);
    const auto cards = random_models::random_cards(n, 5, rng);
    auto mrf = random_models::pairwise_on(cards, random_models::random_forest(n, rng), rng,
                                          trial % 3 == 0 ? 0.3 : 0.0);
    // Sharp unaries make pruning bite.
    for (int v = 0; v < n; ++v) {
      std::vector<double> u(static_cast<std::size_t>(cards[std::size_t(v)]));
      for (auto& x : u) x = -8.0 * double(rng() % 100) / 100.0;
      mrf.set_unary(v, u);
    }
    Evidence ev;
    if (trial % 4 == 0) ev.observe(0, int(rng() % unsigned(cards[0])));
    const auto fg = mrf.to_factor_graph();
    InferenceResult best;
    try {
      best = brute_force(fg, ev, Semiring::Max);
    } catch (const Error&) {
      EXPECT_THROW(tree_bp(mrf, ev, Semiring::Max, pruning()), Error);
      continue;
    }
    const auto plain = tree_bp(mrf, ev, Semiring::Max);
    const auto pruned_run = tree_bp(mrf, ev, Semiring::Max, pruning());
    EXPECT_EQ(plain.pruned_states, 0u);
    EXPECT_NEAR(pruned_run.log_z, best.log_z, kTol);
    EXPECT_NEAR(fg.log_score(pruned_run.map), best.log_z, kTol);
    EXPECT_EQ(pruned_run.map, plain.map);
    pruned += pruned_run.pruned_states;
    ++checked;
  }
  EXPECT_GT(checked, 100);
  EXPECT_GT(pruned, 50u);  // the test is not vacuous
}

// Factor graphs with factors of any arity (table maxima as bounds).
TEST(PruneForMap, FactorGraphTreesKeepTheBruteForceMap) {
  std::mt19937 rng(22);
  for (int trial = 0; trial < 60; ++trial) {
    const auto g = random_models::random_tree_factor_graph(2 + int(rng() % 6), 3, rng, 0.0);
    InferenceResult best;
    try {
      best = brute_force(g, {}, Semiring::Max);
    } catch (const Error&) {
      continue;
    }
    const auto r = tree_bp(g, {}, Semiring::Max, pruning());
    EXPECT_NEAR(g.log_score(r.map), best.log_z, kTol);
    EXPECT_NEAR(r.log_z, best.log_z, kTol);
  }
}

// A tree of distance potentials over body-like points with Gaussian unaries, as in the
// registration (hard evidence on one marker): many states go, the MAP stays.
TEST(PruneForMap, DistanceTreesKeepTheirMap) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<DistancePotential::Point> points(800);
  for (auto& p : points) {  // a cylinder 1.7 m tall
    const double phi = 2 * std::numbers::pi * u(rng);
    p = {0.15 * std::cos(phi), 0.15 * std::sin(phi), 1.7 * u(rng)};
  }
  const int n = 6;
  PairwiseMRF mrf(std::vector<int>(n, int(points.size())));
  for (int v = 0; v < n; ++v) {
    const auto& c = points[std::size_t(v * 97)];
    std::vector<double> unary(points.size());
    for (std::size_t s = 0; s < points.size(); ++s) {
      double d2 = 0.0;
      for (std::size_t k = 0; k < 3; ++k) d2 += (points[s][k] - c[k]) * (points[s][k] - c[k]);
      unary[s] = -d2 / (2 * 0.05 * 0.05);
    }
    mrf.set_unary(v, unary);
  }
  for (int v = 1; v < n; ++v)
    mrf.add_edge(
        v - 1 - (v > 3 ? 2 : 0), v,
        std::make_shared<DistancePotential>(points, points, GaussianProfile{0.1 * v, 0.035}));
  Evidence ev;
  ev.observe(2, 123);
  const auto plain = tree_bp(mrf, ev, Semiring::Max);
  const auto pruned_run = tree_bp(mrf, ev, Semiring::Max, pruning());
  EXPECT_GT(pruned_run.pruned_states, std::size_t(n) * points.size() / 20);  // not vacuous
  EXPECT_EQ(pruned_run.map, plain.map);
  EXPECT_NEAR(pruned_run.log_z, plain.log_z, kTol);
  EXPECT_NEAR(mrf.log_score(pruned_run.map), plain.log_z, kTol);
  EXPECT_EQ(pruned_run.map[2], 123);
}

// Without a bound on some potential nothing is pruned; under Sum the option is refused.
TEST(PruneForMap, NeedsBoundsAndMaxProduct) {
  PairwiseMRF mrf({3, 3});
  mrf.set_unary(0, {0.0, -50.0, -60.0});
  mrf.add_edge(0, 1, std::make_shared<FunctionPotential>(3, 3, [](int i, int j) {
                 return i == j ? 0.0 : -1.0;
               }));
  const auto r = tree_bp(mrf, {}, Semiring::Max, pruning());
  EXPECT_EQ(r.pruned_states, 0u);
  EXPECT_EQ(r.map, (std::vector<int>{0, 0}));
  EXPECT_THROW(tree_bp(mrf, {}, Semiring::Sum, pruning()), ModelError);

  PairwiseMRF tables({3, 3});
  tables.set_unary(0, {0.0, -50.0, -60.0});
  tables.add_edge(
      0, 1,
      std::make_shared<TablePotential>(3, 3, std::vector<double>{0, -1, -1, -1, 0, -1, -1, -1, 0}));
  const auto t = tree_bp(tables, {}, Semiring::Max, pruning());
  EXPECT_EQ(t.pruned_states, 2u);  // states 1 and 2 of variable 0: below -1 (the MAP's score)
  EXPECT_EQ(t.map, (std::vector<int>{0, 0}));
  EXPECT_EQ(t.beliefs[0][1], 0.0);  // pruned states lose their max-marginal
}
