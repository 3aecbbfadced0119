#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pgm/error.hpp"
#include "pgm/evidence.hpp"
#include "pgm/graph.hpp"
#include "pgm/infer/brute_force.hpp"
#include "pgm/infer/solve.hpp"
#include "random_models.hpp"

using namespace pgm;

TEST(Evidence, HardAndSoft) {
  Evidence ev;
  EXPECT_TRUE(ev.empty());
  ev.observe(2, 1);
  const std::vector<double> lik{1.0, 0.0, 2.0};
  ev.set_likelihood(0, lik);
  EXPECT_EQ(ev.observed(2), 1);
  EXPECT_FALSE(ev.observed(0));
  ASSERT_NE(ev.log_likelihood(0), nullptr);
  EXPECT_EQ((*ev.log_likelihood(0))[1], -INFINITY);
  std::vector<double> u{0.0, 0.0, 0.0};
  ev.apply(0, u);
  EXPECT_NEAR(u[2], std::log(2.0), 1e-15);
  std::vector<double> w{0.5, 0.5};
  ev.apply(2, w);
  EXPECT_EQ(w[0], -INFINITY);
  EXPECT_EQ(w[1], 0.5);
  const std::vector<int> cards{3, 2, 2};
  EXPECT_NO_THROW(ev.validate(cards));
  ev.clear(0);
  EXPECT_EQ(ev.log_likelihood(0), nullptr);
}

TEST(Evidence, RejectsBadValues) {
  Evidence ev;
  EXPECT_THROW(ev.observe(-1, 0), EvidenceError);
  EXPECT_THROW(ev.observe(0, -1), EvidenceError);
  const std::vector<double> zero{0.0, 0.0}, nan{NAN, 1.0}, neg{-1.0, 1.0};
  EXPECT_THROW(ev.set_likelihood(0, zero), EvidenceError);
  EXPECT_THROW(ev.set_likelihood(0, nan), EvidenceError);
  EXPECT_THROW(ev.set_likelihood(0, neg), EvidenceError);
  const std::vector<int> cards{2, 2};
  Evidence out_of_range;
  out_of_range.observe(1, 2);
  EXPECT_THROW(out_of_range.validate(cards), EvidenceError);
  Evidence no_var;
  no_var.observe(5, 0);
  EXPECT_THROW(no_var.validate(cards), EvidenceError);
  Evidence wrong_len;
  const std::vector<double> three{1, 1, 1};
  wrong_len.set_likelihood(0, three);
  EXPECT_THROW(wrong_len.validate(cards), EvidenceError);
}

TEST(Models, FactorGraphChecksScopes) {
  FactorGraph g({2, 3});
  EXPECT_THROW(g.add_factor(TableFactor(VarSet{{2, 2}})), ModelError);
  EXPECT_THROW(g.add_factor(TableFactor(VarSet{{1, 2}})), ModelError);
  const auto f = g.add_factor(TableFactor(VarSet{{0, 2}, {1, 3}}, 0.5));
  EXPECT_EQ(g.factors_of(1), std::vector<std::size_t>{f});
  EXPECT_NEAR(g.log_score(std::vector<int>{1, 2}), 0.5, 1e-15);
  EXPECT_THROW(g.log_score(std::vector<int>{1, 3}), ModelError);
  EXPECT_THROW(FactorGraph({0}), ModelError);
}

TEST(Models, PairwiseMrfChecksShapes) {
  PairwiseMRF m({2, 3});
  auto p23 = std::make_shared<TablePotential>(2, 3, std::vector<double>(6, 0.0));
  EXPECT_THROW(m.add_edge(1, 0, p23), ModelError);  // 3 x 2 needed
  EXPECT_THROW(m.add_edge(0, 0, p23), ModelError);
  EXPECT_THROW(m.add_edge(0, 5, p23), ModelError);
  EXPECT_THROW(m.set_unary(0, {0.0}), ModelError);
  EXPECT_THROW(m.set_unary(0, {NAN, 0.0}), ModelError);
  EXPECT_NO_THROW(m.add_edge(0, 1, p23));
  EXPECT_THROW(TablePotential(2, 2, std::vector<double>(3)), ModelError);
}

TEST(Models, ConversionsPreserveTheDistribution) {
  // PairwiseMRF -> FactorGraph -> PairwiseMRF keeps every joint score.
  std::mt19937 rng(1);
  const auto cards = random_models::random_cards(5, 3, rng);
  const auto m = random_models::pairwise_on(cards, {{0, 1}, {3, 1}, {2, 4}, {4, 0}}, rng);
  const auto g = m.to_factor_graph();
  const auto back = PairwiseMRF::from_factor_graph(g);
  std::vector<int> x(5, 0);
  for (int k = 0; k < 200; ++k) {
    for (int v = 0; v < 5; ++v) x[std::size_t(v)] = int(rng() % unsigned(cards[std::size_t(v)]));
    EXPECT_NEAR(m.log_score(x), g.log_score(x), 1e-12);
    EXPECT_NEAR(m.log_score(x), back.log_score(x), 1e-12);
  }
  FactorGraph ternary({2, 2, 2});
  ternary.add_factor(TableFactor(VarSet{{0, 2}, {1, 2}, {2, 2}}));
  EXPECT_THROW(PairwiseMRF::from_factor_graph(ternary), ModelError);
}

TEST(Models, TablePotentialKernelMatchesReference) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    const int r = 1 + int(rng() % 7), c = 1 + int(rng() % 7);
    TablePotential t(r, c, random_models::log_table(std::size_t(r * c), rng, 0.2));
    for (auto dir : {Direction::RowToCol, Direction::ColToRow})
      for (auto s : {Semiring::Sum, Semiring::Max}) {
        const std::size_t n_in = dir == Direction::RowToCol ? std::size_t(r) : std::size_t(c);
        const std::size_t n_out = dir == Direction::RowToCol ? std::size_t(c) : std::size_t(r);
        auto in = random_models::log_table(n_in, rng, 0.3);
        std::vector<double> fast(n_out), ref(n_out);
        EXPECT_EQ(t.message(dir, s, in, fast, {}), MessageKernel::DenseTable);
        reference_message(t, dir, s, in, ref);
        for (std::size_t k = 0; k < n_out; ++k) {
          if (std::isinf(ref[k]))
            EXPECT_EQ(fast[k], ref[k]);
          else
            EXPECT_NEAR(fast[k], ref[k], 1e-12);
        }
      }
  }
  EXPECT_EQ(message_kernel_from_string("spatial"), MessageKernel::Spatial);
  EXPECT_THROW(message_kernel_from_string("fast"), Error);
}

TEST(Solve, AutoPicksExactAlgorithms) {
  std::mt19937 rng(4);
  const auto cards = random_models::random_cards(6, 3, rng);
  const auto tree =
      random_models::pairwise_on(cards, random_models::random_forest(6, rng, 0.0), rng)
          .to_factor_graph();
  EXPECT_EQ(solve(tree, {}, Semiring::Sum).algorithm, "tree_bp");
  const auto loop =
      random_models::pairwise_on(cards, {{0, 1}, {1, 2}, {2, 0}, {3, 4}}, rng).to_factor_graph();
  const auto r = solve(loop, {}, Semiring::Sum);
  EXPECT_EQ(r.algorithm, "junction_tree");
  EXPECT_TRUE(r.exact);
  EXPECT_NEAR(r.log_z, brute_force(loop, {}, Semiring::Sum).log_z, 1e-9);
  // A budget too small for the clique sends auto to loopy BP, which says it is approximate.
  SolveOptions small;
  small.junction_tree.max_clique_bytes = 8;
  const auto approx = solve(loop, {}, Semiring::Sum, small);
  EXPECT_EQ(approx.algorithm, "loopy_bp");
  EXPECT_FALSE(approx.exact);
  EXPECT_EQ(algorithm_from_string("jtree"), Algorithm::JunctionTree);
  EXPECT_THROW(algorithm_from_string("magic"), Error);
}
