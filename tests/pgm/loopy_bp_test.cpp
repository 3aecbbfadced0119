#include "pgm/infer/loopy_bp.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <random>

#include "pgm/build.hpp"
#include "pgm/error.hpp"
#include "pgm/infer/brute_force.hpp"
#include "pgm/infer/junction_tree.hpp"
#include "pgm/infer/tree_bp.hpp"
#include "pgm/potentials.hpp"
#include "random_models.hpp"

using namespace pgm;

namespace {

// An Ising-like grid with couplings of strength `coupling` and random fields.
PairwiseMRF ising_grid(int rows, int cols, double coupling, std::mt19937& rng) {
  PairwiseMRF m(std::vector<int>(std::size_t(rows * cols), 2));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int v = 0; v < rows * cols; ++v) {
    const double h = 0.5 * u(rng);
    m.set_unary(v, {h, -h});
  }
  for (auto [a, b] : grid_edges(rows, cols)) {
    const double j = coupling * u(rng);
    m.add_edge(a, b, std::make_shared<TablePotential>(2, 2, std::vector<double>{j, -j, -j, j}));
  }
  return m;
}

}  // namespace

TEST(LoopyBP, ExactOnTreesForBothSchedules) {
  // On a tree BP's fixed point is exact, and the Bethe free energy is the exact log Z.
  std::mt19937 rng(3);
  for (int trial = 0; trial < 30; ++trial) {
    const int n = 2 + int(rng() % 7);
    const auto cards = random_models::random_cards(n, 3, rng);
    const auto mrf = random_models::pairwise_on(cards, random_models::random_forest(n, rng), rng);
    const auto exact = tree_bp(mrf, {}, Semiring::Sum);
    for (auto schedule : {LoopySchedule::Flooding, LoopySchedule::Residual}) {
      LoopyBPOptions o;
      o.schedule = schedule;
      o.tolerance = 1e-13;
      const auto r = loopy_bp(mrf, {}, Semiring::Sum, o);
      EXPECT_TRUE(r.converged);
      EXPECT_FALSE(r.exact);
      // Tolerance: converged to 1e-13 in message max-norm; beliefs then agree to ~1e-12.
      EXPECT_LT(random_models::max_marginal_error(r, exact), 1e-10);
      EXPECT_NEAR(r.log_z, exact.log_z, 1e-9);
    }
  }
}

TEST(LoopyBP, MaxProductOnATreeFindsTheMap) {
  std::mt19937 rng(8);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 3 + int(rng() % 6);
    const auto cards = random_models::random_cards(n, 3, rng);
    const auto mrf =
        random_models::pairwise_on(cards, random_models::random_forest(n, rng, 0.0), rng);
    const auto best = brute_force(mrf.to_factor_graph(), {}, Semiring::Max);
    const auto r = loopy_bp(mrf, {}, Semiring::Max);
    EXPECT_TRUE(r.converged);
    // Without ties (continuous random potentials) local argmaxes of exact max-marginals are the
    // MAP.
    EXPECT_NEAR(r.log_z, best.log_z, 1e-9);
  }
}

TEST(LoopyBP, WeakCouplingGridIsCloseToExact) {
  // Weak couplings: BP is accurate. Tolerance 0.02 on marginals is the known accuracy of BP at
  // coupling 0.2 on a 4x4 grid (measured ~3e-3), far below what a wrong update would give.
  std::mt19937 rng(4);
  const auto mrf = ising_grid(4, 4, 0.2, rng);
  const auto exact = brute_force(mrf.to_factor_graph(), {}, Semiring::Sum);
  for (auto schedule : {LoopySchedule::Flooding, LoopySchedule::Residual}) {
    LoopyBPOptions o;
    o.schedule = schedule;
    const auto r = loopy_bp(mrf, {}, Semiring::Sum, o);
    EXPECT_TRUE(r.converged);
    EXPECT_LT(r.residual, o.tolerance);
    EXPECT_LT(random_models::max_marginal_error(r, exact), 0.02);
    EXPECT_NEAR(r.log_z, exact.log_z, 0.05);
  }
}

TEST(LoopyBP, ReportsWhenItDoesNotConverge) {
  std::mt19937 rng(1);
  const auto mrf = ising_grid(5, 5, 3.0, rng);  // strong frustrated couplings
  LoopyBPOptions o;
  o.schedule = LoopySchedule::Flooding;
  o.max_iterations = 3;
  const auto r = loopy_bp(mrf, {}, Semiring::Sum, o);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations, 3u);
  EXPECT_GT(r.residual, o.tolerance);
  EXPECT_FALSE(r.exact);
}

TEST(LoopyBP, DampingReachesTheSameFixedPoint) {
  std::mt19937 rng(6);
  const auto mrf = ising_grid(4, 4, 0.3, rng);
  LoopyBPOptions plain, damped;
  plain.schedule = damped.schedule = LoopySchedule::Flooding;
  damped.damping = 0.5;
  plain.tolerance = damped.tolerance = 1e-12;
  const auto a = loopy_bp(mrf, {}, Semiring::Sum, plain);
  const auto b = loopy_bp(mrf, {}, Semiring::Sum, damped);
  ASSERT_TRUE(a.converged && b.converged);
  EXPECT_LT(random_models::max_marginal_error(a, b), 1e-9);
  EXPECT_GT(b.iterations, a.iterations);
}

TEST(LoopyBP, EvidenceAndFactorGraphs) {
  std::mt19937 rng(9);
  const auto g = random_models::random_tree_factor_graph(7, 3, rng);
  Evidence ev;
  ev.observe(0, 0);
  std::vector<double> lik(std::size_t(g.card(3)), 1.0);
  lik[0] = 3.0;
  ev.set_likelihood(3, lik);
  const auto exact = brute_force(g, ev, Semiring::Sum);
  LoopyBPOptions o;
  o.tolerance = 1e-13;
  const auto r = loopy_bp(g, ev, Semiring::Sum, o);
  EXPECT_LT(random_models::max_marginal_error(r, exact), 1e-10);
  EXPECT_NEAR(r.log_z, exact.log_z, 1e-9);
  EXPECT_DOUBLE_EQ(r.beliefs[0][0], 1.0);
}

TEST(LoopyBP, RejectsBadOptions) {
  PairwiseMRF m({2});
  LoopyBPOptions o;
  o.damping = 1.0;
  EXPECT_THROW(loopy_bp(m, {}, Semiring::Sum, o), Error);
}

TEST(LoopyBP, FloodingIsDeterministicAcrossThreads) {
  std::mt19937 rng(12);
  const auto mrf = ising_grid(12, 12, 0.5, rng);
  LoopyBPOptions o;
  o.schedule = LoopySchedule::Flooding;
  o.max_iterations = 50;
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto a = loopy_bp(mrf, {}, Semiring::Sum, o);
  omp_set_num_threads(2);
  const auto b = loopy_bp(mrf, {}, Semiring::Sum, o);
  omp_set_num_threads(before);
  EXPECT_EQ(a.beliefs, b.beliefs);
  EXPECT_EQ(a.log_z, b.log_z);
}

TEST(LoopyBP, ComputedPotentialsGiveTheTablesBetheLogZ) {
  // A 4-cycle of distance potentials against the same model as dense tables and as a factor
  // graph: the Bethe log Z goes through each potential's own message kernel, so the three must
  // agree to rounding (reference kernels: no sum tolerance involved).
  std::mt19937 rng(21);
  const auto [computed, tables] =
      random_models::distance_cycle(4, 40, GaussianProfile{0.4, 0.2}, -2.0, rng);
  LoopyBPOptions o;
  o.tolerance = 1e-12;
  o.messages.kernel = MessageKernel::Reference;
  const auto a = loopy_bp(computed, {}, Semiring::Sum, o);
  const auto b = loopy_bp(tables, {}, Semiring::Sum, o);
  const auto c = loopy_bp(tables.to_factor_graph(), {}, Semiring::Sum, o);
  ASSERT_TRUE(a.converged && b.converged && c.converged);
  EXPECT_NEAR(a.log_z, b.log_z, 1e-9);
  EXPECT_NEAR(a.log_z, c.log_z, 1e-9);
  // A loop makes Bethe approximate: it is not the exact value, but close at this coupling.
  const auto exact = junction_tree(tables.to_factor_graph(), {}, Semiring::Sum);
  EXPECT_NEAR(a.log_z, exact.log_z, 0.05);
}
