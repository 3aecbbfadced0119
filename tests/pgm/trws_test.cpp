// TRW-S against exact answers: brute force on small models, the junction tree on the shared
// UAI instances. Its bound must never fall below the optimum, and on trees it closes the gap.

#include "pgm/infer/trws.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "pgm/build.hpp"
#include "pgm/error.hpp"
#include "pgm/infer/brute_force.hpp"
#include "pgm/infer/junction_tree.hpp"
#include "pgm/infer/loopy_bp.hpp"
#include "pgm/io/uai.hpp"
#include "pgm/potentials.hpp"
#include "random_models.hpp"
#include "test_support.hpp"

using namespace pgm;

namespace {

// Sums of a few hundred terms in [-2, 2]: 1e-9 is far above rounding and far below any real gap.
constexpr double kTol = 1e-9;

void expect_valid(const InferenceResult& r, const PairwiseMRF& mrf, double optimum) {
  EXPECT_EQ(r.algorithm, "trws");
  EXPECT_NEAR(r.log_z, mrf.log_score(r.map), kTol);
  EXPECT_LE(r.log_z, optimum + kTol);
  EXPECT_GE(r.bound, optimum - kTol);  // the answer is within the gap of the optimum
}

}  // namespace

TEST(Trws, ExactOnTrees) {
  // On a forest TRW-S is max-product BP: the bound meets the optimum and the answer is optimal.
  std::mt19937 rng(31);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 2 + int(rng() % 8);
    const auto cards = random_models::random_cards(n, 4, rng);
    const auto mrf = random_models::pairwise_on(cards, random_models::random_forest(n, rng), rng,
                                                trial % 3 == 0 ? 0.2 : 0.0);
    InferenceResult exact;
    try {
      exact = brute_force(mrf.to_factor_graph(), {}, Semiring::Max);
    } catch (const ModelError&) {  // every assignment has probability zero
      EXPECT_THROW(trws(mrf, {}), ModelError);
      continue;
    }
    const auto r = trws(mrf, {});
    expect_valid(r, mrf, exact.log_z);
    EXPECT_NEAR(r.log_z, exact.log_z, kTol) << "trial " << trial;
    EXPECT_NEAR(r.bound, exact.log_z, kTol) << "trial " << trial;
    EXPECT_TRUE(r.exact);
  }
}

TEST(Trws, BoundsTheOptimumOnLoopyModels) {
  std::mt19937 rng(32);
  int closed = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const auto cards = random_models::random_cards(9, 3, rng);
    const auto mrf = random_models::pairwise_on(cards, grid_edges(3, 3), rng);
    const auto exact = brute_force(mrf.to_factor_graph(), {}, Semiring::Max);
    const auto r = trws(mrf, {});
    expect_valid(r, mrf, exact.log_z);
    if (r.exact) {
      EXPECT_NEAR(r.log_z, exact.log_z, kTol);
      ++closed;
    }
  }
  EXPECT_GT(closed, 0);  // small random grids are often LP-tight
}

TEST(Trws, HonoursEvidence) {
  std::mt19937 rng(33);
  const auto mrf = random_models::pairwise_on(std::vector<int>(9, 3), grid_edges(3, 3), rng);
  Evidence ev;
  ev.observe(4, 2);
  std::vector<double> lik{1.0, 0.0, 5.0};
  ev.set_likelihood(0, lik);
  const auto exact = brute_force(mrf.to_factor_graph(), ev, Semiring::Max);
  const auto r = trws(mrf, ev);
  EXPECT_EQ(r.map[4], 2);
  EXPECT_NE(r.map[0], 1);
  EXPECT_LE(r.log_z, exact.log_z + kTol);
  EXPECT_GE(r.bound, exact.log_z - kTol);
}

TEST(Trws, ComputedPotentialsMatchTheirTables) {
  // A cycle of distance potentials and the same as dense tables: the same messages, bound and
  // answer (reference kernels, so to rounding).
  std::mt19937 rng(34);
  const auto [computed, tables] =
      random_models::distance_cycle(5, 30, GaussianProfile{0.3, 0.1}, -3.0, rng);
  TrwsOptions o;
  o.messages.kernel = MessageKernel::Reference;
  const auto a = trws(computed, {}, o), b = trws(tables, {}, o);
  EXPECT_EQ(a.map, b.map);
  EXPECT_NEAR(a.bound, b.bound, kTol);
  const auto exact = junction_tree(tables.to_factor_graph(), {}, Semiring::Max);
  expect_valid(a, computed, exact.log_z);
}

TEST(Trws, RejectsFactorsOverThreeVariables) {
  FactorGraph g({2, 2, 2});
  g.add_factor(TableFactor(VarSet{{Var{0, 2}, Var{1, 2}, Var{2, 2}}}, std::vector<double>(8, 0.0)));
  EXPECT_THROW(trws(g, {}), ModelError);
  TrwsOptions none;
  none.max_iterations = 0;
  EXPECT_THROW(trws(PairwiseMRF(std::vector<int>{2}), {}, none), Error);
}

TEST(Trws, AtLeastAsGoodAsLoopyMaxProductOnATruncatedGrid) {
  // 100 x 100 grid, 16 labels, a truncated linear smoothness term and noisy unaries: the
  // classic setting where TRW-S beats loopy max-product.
  constexpr int kSide = 100, kLabels = 16;
  std::mt19937 rng(35);
  std::normal_distribution<double> noise(0.0, 3.0);
  std::vector<double> smooth;
  for (int a = 0; a < kLabels; ++a)
    for (int b = 0; b < kLabels; ++b) smooth.push_back(-std::min(std::abs(a - b), 3));
  const auto psi = std::make_shared<TablePotential>(kLabels, kLabels, smooth);
  PairwiseMRF mrf(std::vector<int>(kSide * kSide, kLabels));
  for (int v = 0; v < kSide * kSide; ++v) {
    const int truth = (v % kSide) * kLabels / kSide;  // a ramp across the image
    std::vector<double> unary(kLabels);
    for (int l = 0; l < kLabels; ++l) unary[std::size_t(l)] = -std::abs(l - truth + noise(rng));
    mrf.set_unary(v, std::move(unary));
  }
  for (auto [a, b] : grid_edges(kSide, kSide)) mrf.add_edge(a, b, psi);
  TrwsOptions t;
  t.max_iterations = 30;
  const auto r = trws(mrf, {}, t);
  LoopyBPOptions l;
  l.schedule = LoopySchedule::Flooding;
  l.max_iterations = 50;
  l.damping = 0.5;
  const auto loopy = loopy_bp(mrf, {}, Semiring::Max, l);
  EXPECT_GE(r.log_z, loopy.log_z);
  EXPECT_GE(r.bound, r.log_z);
  std::cout << "TRW-S score " << r.log_z << ", bound " << r.bound << ", loopy max-product "
            << loopy.log_z << '\n';
}

TEST(Trws, BoundsTheSharedPairwiseInstances) {
  for (const std::string name : {"spec-example/markov.uai", "uai2014-map/Segmentation_12.uai",
                                 "uai2014/Grids_12.uai", "uai2014/Segmentation_11.uai"}) {
    const auto path = test_support::data_file("uai/" + name);
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data not found: " << path;
    const auto model = read_uai_model(path);
    const auto exact = junction_tree(model.graph, {}, Semiring::Max);
    const auto r = trws(model.graph, {});
    const double scale = std::max(1.0, std::abs(exact.log_z));
    EXPECT_NEAR(r.log_z, model.graph.log_score(r.map), kTol * scale) << name;
    EXPECT_LE(r.log_z, exact.log_z + kTol * scale) << name;
    EXPECT_GE(r.bound, exact.log_z - kTol * scale) << name;
    std::cout << name << ": optimum " << exact.log_z << ", TRW-S " << r.log_z << ", bound "
              << r.bound << ", " << r.iterations << " iterations\n";
  }
}
