#include "pgm/infer/tree_bp.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <random>

#include "pgm/error.hpp"
#include "pgm/infer/brute_force.hpp"
#include "random_models.hpp"

using namespace pgm;

namespace {

// Tolerance: both sides are exact double computations of ~20 log-space terms; 1e-9 leaves room
// for rounding in log-sum-exp while catching any real error.
constexpr double kTol = 1e-9;

void expect_same_marginals(const InferenceResult& a, const InferenceResult& b) {
  ASSERT_EQ(a.beliefs.size(), b.beliefs.size());
  for (std::size_t v = 0; v < a.beliefs.size(); ++v)
    for (std::size_t k = 0; k < a.beliefs[v].size(); ++k)
      EXPECT_NEAR(a.beliefs[v][k], b.beliefs[v][k], kTol) << "variable " << v << " state " << k;
}

Evidence random_evidence(const std::vector<int>& cards, std::mt19937& rng) {
  Evidence ev;
  for (int v = 0; v < int(cards.size()); ++v) {
    const unsigned r = rng() % 8;
    if (r == 0) ev.observe(v, int(rng() % unsigned(cards[std::size_t(v)])));
    if (r == 1) {
      std::vector<double> lik(static_cast<std::size_t>(cards[std::size_t(v)]));
      for (auto& l : lik) l = 0.1 + double(rng() % 100) / 50.0;
      ev.set_likelihood(v, lik);
    }
  }
  return ev;
}

double score_with_evidence(const FactorGraph& g, const Evidence& ev, const std::vector<int>& x) {
  double s = g.log_score(x);
  for (const auto& [v, l] : ev.soft()) s += l[std::size_t(x[std::size_t(v)])];
  return s;
}

}  // namespace

TEST(TreeBP, PairwiseForestsMatchBruteForce) {
  std::mt19937 rng(11);
  int checked = 0;
  for (int trial = 0; trial < 120; ++trial) {
    const int n = 2 + int(rng() % 8);
    const auto cards = random_models::random_cards(n, 4, rng);
    const auto mrf = random_models::pairwise_on(cards, random_models::random_forest(n, rng), rng,
                                                trial % 3 == 0 ? 0.3 : 0.0);
    const auto fg = mrf.to_factor_graph();
    const Evidence ev = random_evidence(cards, rng);
    InferenceResult exact;
    try {
      exact = brute_force(fg, ev, Semiring::Sum);
    } catch (const Error&) {
      EXPECT_THROW(tree_bp(mrf, ev, Semiring::Sum), Error);  // zero probability: both refuse
      continue;
    }
    const auto sum = tree_bp(mrf, ev, Semiring::Sum);
    EXPECT_TRUE(sum.exact);
    EXPECT_NEAR(sum.log_z, exact.log_z, kTol);
    expect_same_marginals(sum, exact);

    const auto best = brute_force(fg, ev, Semiring::Max);
    const auto max = tree_bp(mrf, ev, Semiring::Max);
    EXPECT_NEAR(max.log_z, best.log_z, kTol);
    EXPECT_NEAR(score_with_evidence(fg, ev, max.map), best.log_z, kTol);  // a true optimum
    expect_same_marginals(max, best);                                     // max-marginals
    for (const auto& [v, s] : ev.hard()) EXPECT_EQ(max.map[std::size_t(v)], s);
    ++checked;
  }
  EXPECT_GT(checked, 80);
}

TEST(TreeBP, FactorGraphTreesOfAnyArityMatchBruteForce) {
  std::mt19937 rng(5);
  int checked = 0;
  for (int trial = 0; trial < 80; ++trial) {
    const auto g =
        random_models::random_tree_factor_graph(2 + int(rng() % 7), 3, rng, trial % 2 ? 0.2 : 0.0);
    ASSERT_TRUE(is_forest(g));
    const Evidence ev = random_evidence(g.cards(), rng);
    InferenceResult exact;
    try {
      exact = brute_force(g, ev, Semiring::Sum);
    } catch (const EvidenceError&) {
      EXPECT_THROW(tree_bp(g, ev, Semiring::Sum), EvidenceError);
      continue;
    } catch (const ModelError&) {
      EXPECT_THROW(tree_bp(g, ev, Semiring::Sum), ModelError);
      continue;
    }
    const auto sum = tree_bp(g, ev, Semiring::Sum);
    EXPECT_NEAR(sum.log_z, exact.log_z, kTol);
    expect_same_marginals(sum, exact);
    const auto best = brute_force(g, ev, Semiring::Max);
    const auto max = tree_bp(g, ev, Semiring::Max);
    EXPECT_NEAR(score_with_evidence(g, ev, max.map), best.log_z, kTol);
    EXPECT_NEAR(max.log_z, best.log_z, kTol);
    ++checked;
  }
  EXPECT_GT(checked, 60);
}

TEST(TreeBP, MapIsConsistentUnderTies) {
  // A chain whose potentials are all equal: every assignment ties. Back-tracking must still return
  // one assignment that attains the maximum (not a mix of per-variable argmaxes).
  PairwiseMRF m({3, 3, 3});
  // psi favours equal neighbours; unaries tie between states 0 and 2.
  std::vector<double> eq(9, -5.0);
  for (int i = 0; i < 3; ++i) eq[std::size_t(i * 4)] = 0.0;
  auto psi = std::make_shared<TablePotential>(3, 3, eq);
  m.add_edge(0, 1, psi);
  m.add_edge(1, 2, psi);
  m.set_unary(0, {1.0, 0.0, 1.0});
  const auto r = tree_bp(m, {}, Semiring::Max);
  EXPECT_EQ(r.map[0], r.map[1]);
  EXPECT_EQ(r.map[1], r.map[2]);
  EXPECT_NEAR(m.log_score(r.map), 1.0, 1e-12);
}

TEST(TreeBP, RefusesCyclesAndZeroProbabilityEvidence) {
  PairwiseMRF m({2, 2, 2});
  auto psi =
      std::make_shared<TablePotential>(2, 2, std::vector<double>{0, -INFINITY, -INFINITY, 0});
  m.add_edge(0, 1, psi);
  m.add_edge(1, 2, psi);
  Evidence ev;
  ev.observe(0, 0);
  ev.observe(2, 1);  // forced equal along the chain: impossible
  EXPECT_THROW(tree_bp(m, ev, Semiring::Sum), EvidenceError);
  EXPECT_THROW(tree_bp(m, ev, Semiring::Max), EvidenceError);
  m.add_edge(2, 0, psi);
  EXPECT_FALSE(is_forest(m));
  EXPECT_THROW(tree_bp(m, {}, Semiring::Sum), UnsupportedError);
  Evidence bad;
  bad.observe(1, 2);
  EXPECT_THROW(tree_bp(PairwiseMRF({2, 2}), bad, Semiring::Sum), EvidenceError);
}

TEST(TreeBP, ManyFactorsDoNotUnderflow) {
  // A chain of 3000 variables with small potentials: Z is far below the double range in linear
  // space (each factor ~ e^-1), but log space keeps log Z exact. Closed form: every edge potential
  // is a constant c, so log Z = n log 2 + (n - 1) log c.
  const int n = 3000;
  PairwiseMRF m(std::vector<int>(n, 2));
  auto psi = std::make_shared<TablePotential>(2, 2, std::vector<double>(4, -1.0));
  for (int v = 0; v + 1 < n; ++v) m.add_edge(v, v + 1, psi);
  const auto r = tree_bp(m, {}, Semiring::Sum);
  EXPECT_NEAR(r.log_z, n * std::log(2.0) - (n - 1), 1e-8);
  EXPECT_NEAR(r.beliefs[1500][0], 0.5, 1e-12);
}

TEST(TreeBP, SameAnswerWhateverTheThreadCount) {
  std::mt19937 rng(2);
  const auto cards = random_models::random_cards(30, 40, rng);
  const auto mrf = random_models::pairwise_on(cards, random_models::random_forest(30, rng), rng);
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto a = tree_bp(mrf, {}, Semiring::Sum);
  omp_set_num_threads(2);
  const auto b = tree_bp(mrf, {}, Semiring::Sum);
  omp_set_num_threads(before);
  EXPECT_EQ(a.log_z, b.log_z);
  EXPECT_EQ(a.beliefs, b.beliefs);
}

// map_only skips the distribute pass: the same MAP and log_z as the full run, no beliefs.
TEST(TreeBP, MapOnlyMatchesTheFullRun) {
  std::mt19937 rng(31);
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 2 + int(rng() % 8);
    const auto cards = random_models::random_cards(n, 4, rng);
    const auto mrf =
        random_models::pairwise_on(cards, random_models::random_forest(n, rng), rng, 0.0);
    const Evidence ev = random_evidence(cards, rng);
    TreeBPOptions map_only;
    map_only.map_only = true;
    InferenceResult full;
    try {
      full = tree_bp(mrf, ev, Semiring::Max);
    } catch (const Error&) {
      continue;
    }
    const auto fast = tree_bp(mrf, ev, Semiring::Max, map_only);
    EXPECT_EQ(fast.map, full.map);
    EXPECT_EQ(fast.log_z, full.log_z);
    EXPECT_TRUE(fast.beliefs.empty());
    const auto fg = mrf.to_factor_graph();
    EXPECT_NEAR(score_with_evidence(fg, ev, fast.map), brute_force(fg, ev, Semiring::Max).log_z,
                kTol);
  }
  TreeBPOptions map_only;
  map_only.map_only = true;
  EXPECT_THROW(tree_bp(PairwiseMRF({2, 2}), {}, Semiring::Sum, map_only), ModelError);
}
