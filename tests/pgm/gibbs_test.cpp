// Gibbs sampling against exact marginals (brute force): the error falls as samples grow, the
// evidence holds, the answer does not depend on the thread count, and R-hat tells mixed chains
// from stuck ones.

#include "pgm/infer/gibbs.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <iostream>
#include <random>

#include "pgm/build.hpp"
#include "pgm/error.hpp"
#include "pgm/infer/brute_force.hpp"
#include "random_models.hpp"

using namespace pgm;

namespace {

GibbsOptions with_samples(std::size_t samples) {
  GibbsOptions o;
  o.samples = samples;
  o.burn_in = 200;
  return o;
}

}  // namespace

class GibbsBlocks : public ::testing::TestWithParam<std::size_t> {};

TEST_P(GibbsBlocks, ErrorFallsAsSamplesGrow) {
  // Loopy 3x3 grids and random trees with factors of arity 1-3, single-site (0) and with blocks
  // of up to 9 states. The Monte Carlo error falls like 1 / sqrt(samples): 100 times the samples
  // should cut it several times over; 0.02 at 4 x 20,000 sweeps is about ten standard errors for
  // these weakly coupled models.
  const auto with_samples = [](std::size_t samples) {
    GibbsOptions o = ::with_samples(samples);
    o.block_states = GetParam();
    return o;
  };
  std::mt19937 rng(41);
  double small_total = 0.0, large_total = 0.0;
  for (int trial = 0; trial < 8; ++trial) {
    const FactorGraph g = trial % 2
                              ? random_models::random_tree_factor_graph(7, 3, rng)
                              : random_models::pairwise_on(random_models::random_cards(9, 3, rng),
                                                           grid_edges(3, 3), rng)
                                    .to_factor_graph();
    const auto exact = brute_force(g, {}, Semiring::Sum);
    const auto small = gibbs(g, {}, with_samples(200));
    const auto large = gibbs(g, {}, with_samples(20000));
    EXPECT_EQ(large.algorithm, "gibbs");
    EXPECT_TRUE(std::isnan(large.log_z));
    small_total += random_models::max_marginal_error(small, exact);
    const double large_error = random_models::max_marginal_error(large, exact);
    large_total += large_error;
    EXPECT_LT(large_error, 0.02) << "trial " << trial;
    EXPECT_LT(large.r_hat, 1.05) << "trial " << trial;
    EXPECT_GT(large.ess, 1000.0) << "trial " << trial;
  }
  EXPECT_LT(large_total, 0.3 * small_total);
  std::cout << "summed max marginal error: " << small_total << " at 200 sweeps a chain, "
            << large_total << " at 20,000\n";
}
INSTANTIATE_TEST_SUITE_P(SingleSiteAndBlocks, GibbsBlocks, ::testing::Values(0, 9));

TEST(Gibbs, HonoursEvidence) {
  std::mt19937 rng(42);
  const auto mrf = random_models::pairwise_on(std::vector<int>(6, 3), grid_edges(2, 3), rng);
  Evidence ev;
  ev.observe(1, 2);
  std::vector<double> lik{1.0, 0.0, 4.0};
  ev.set_likelihood(4, lik);
  const auto exact = brute_force(mrf.to_factor_graph(), ev, Semiring::Sum);
  const auto r = gibbs(mrf, ev, with_samples(20000));
  EXPECT_EQ(r.beliefs[1][2], 1.0);
  EXPECT_EQ(r.beliefs[4][1], 0.0);
  EXPECT_LT(random_models::max_marginal_error(r, exact), 0.02);
}

TEST(Gibbs, SameAnswerOnAnyThreadCount) {
  std::mt19937 rng(43);
  const auto mrf = random_models::pairwise_on(std::vector<int>(9, 2), grid_edges(3, 3), rng);
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto a = gibbs(mrf, {}, with_samples(500));
  omp_set_num_threads(2);
  const auto b = gibbs(mrf, {}, with_samples(500));
  omp_set_num_threads(before);
  EXPECT_EQ(a.beliefs, b.beliefs);
  EXPECT_EQ(a.r_hat, b.r_hat);
  GibbsOptions other = with_samples(500);
  other.seed = 7;
  EXPECT_NE(gibbs(mrf, {}, other).beliefs, a.beliefs);
}

TEST(Gibbs, RHatFlagsChainsStuckInDifferentModes) {
  // Two variables that must agree (log coupling 40): single-site Gibbs never crosses between
  // the two modes, so chains that start apart disagree for ever.
  PairwiseMRF mrf(std::vector<int>{2, 2});
  mrf.add_edge(0, 1, std::make_shared<TablePotential>(2, 2, std::vector<double>{40, 0, 0, 40}));
  GibbsOptions o = with_samples(2000);
  o.chains = 8;
  const auto r = gibbs(mrf, {}, o);
  EXPECT_GT(r.r_hat, 1.5) << "R-hat " << r.r_hat;
  EXPECT_FALSE(r.converged);
}

TEST(Gibbs, BlockUpdatesCrossTheModesOfADeterministicFactor) {
  // c = a XOR b with c observed 1: (a, b) is (1, 0) or (0, 1), and a single-site update can
  // change neither alone. Drawing the factor's three variables jointly moves between them.
  FactorGraph g(std::vector<int>{2, 2, 2, 2});
  std::vector<double> xor_table(8);
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int c = 0; c < 2; ++c)
        xor_table[std::size_t(4 * a + 2 * b + c)] = c == (a ^ b) ? 0.0 : -INFINITY;
  g.add_factor(TableFactor(VarSet{{0, 2}, {1, 2}, {2, 2}}, xor_table));
  g.add_factor(TableFactor(VarSet{{1, 2}}, std::vector<double>{std::log(0.2), std::log(0.8)}));
  g.add_factor(TableFactor(VarSet{{3, 2}, {0, 2}}, std::vector<double>{0.0, 0.5, 0.3, -0.2}));
  Evidence e;
  e.observe(2, 1);
  const InferenceResult exact = brute_force(g, e, Semiring::Sum);
  GibbsOptions o = with_samples(5000);
  o.chains = 8;
  const InferenceResult single = gibbs(g, e, o);
  o.block_states = 8;
  const InferenceResult block = gibbs(g, e, o);
  double single_error = 0.0, block_error = 0.0;
  for (std::size_t v = 0; v < 4; ++v)
    for (std::size_t k = 0; k < 2; ++k) {
      single_error = std::max(single_error, std::abs(single.beliefs[v][k] - exact.beliefs[v][k]));
      block_error = std::max(block_error, std::abs(block.beliefs[v][k] - exact.beliefs[v][k]));
    }
  // Frozen chains: each holds P(a = 1) at 0 or 1 against the true 0.2, so the answer is the
  // share of chains that started at a = 1, and R-hat is infinite. Mixed: 0.02 is about ten
  // standard errors of 8 x 5,000 sweeps.
  EXPECT_GT(single.r_hat, 1.5) << "single-site error " << single_error;
  EXPECT_FALSE(single.converged);
  EXPECT_LT(block_error, 0.02);
  EXPECT_TRUE(block.converged) << "R-hat " << block.r_hat;
}

TEST(Gibbs, RejectsAModelWithNoPossibleState) {
  PairwiseMRF mrf(std::vector<int>{2, 2});
  mrf.add_edge(0, 1, std::make_shared<TablePotential>(2, 2, std::vector<double>(4, -INFINITY)));
  EXPECT_THROW(gibbs(mrf, {}), ModelError);
  GibbsOptions none;
  none.chains = 0;
  EXPECT_THROW(gibbs(PairwiseMRF(std::vector<int>{2}), {}, none), Error);
}
