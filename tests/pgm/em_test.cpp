// EM learning of a Bayesian network's tables, against closed forms (counting on complete data),
// brute-force likelihoods, and networks that drew the data.

#include "pgm/learn/em.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <random>
#include <sstream>

#include "enumerate.hpp"
#include "pgm/error.hpp"

using namespace pgm;

namespace {

// A random network over `n` variables: variable v's parents are up to two of the earlier ones;
// table entries drawn away from 0 so every state is seen in a few thousand samples.
BayesNet random_net(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.2, 1.0);
  std::vector<int> cards;
  for (int v = 0; v < n; ++v) cards.push_back(2 + int(rng() % 2));
  FactorGraph g(cards);
  std::vector<int> child;
  for (int v = 0; v < n; ++v) {
    std::vector<Var> scope{{v, cards[std::size_t(v)]}};
    for (int k = 0; k < 2 && v > 0; ++k) {
      const int p = int(rng() % unsigned(v));
      if (std::none_of(scope.begin(), scope.end(), [&](const Var& x) { return x.id == p; }))
        scope.push_back({p, cards[std::size_t(p)]});
    }
    const VarSet s(scope);
    // Row-normalised over the child: draw, then divide per parent state.
    TableFactor t(s);
    auto values = t.log_values();
    std::vector<double> linear(values.size());
    for (auto& x : linear) x = u(rng);
    std::size_t child_stride = 1;
    for (std::size_t j = s.size(); j-- > 0 && s[j].id != v;) child_stride *= std::size_t(s[j].card);
    for (std::size_t i = 0; i < linear.size(); ++i) {
      if ((i / child_stride) % std::size_t(cards[std::size_t(v)]) != 0) continue;
      double total = 0;
      for (int k = 0; k < cards[std::size_t(v)]; ++k)
        total += linear[i + std::size_t(k) * child_stride];
      for (int k = 0; k < cards[std::size_t(v)]; ++k)
        values[i + std::size_t(k) * child_stride] =
            std::log(linear[i + std::size_t(k) * child_stride] / total);
    }
    g.add_factor(std::move(t));
    child.push_back(v);
  }
  return BayesNet(std::move(g), child);
}

Samples complete_samples(const BayesNet& net, std::size_t count, std::uint64_t seed) {
  Samples s;
  for (std::size_t v = 0; v < net.num_vars(); ++v) s.columns.push_back(int(v));
  s.rows = forward_sample(net, count, seed);
  return s;
}

// Hides each cell with probability `share` (missing completely at random).
Samples hide(Samples s, double share, std::mt19937& rng) {
  std::bernoulli_distribution hidden(share);
  for (auto& row : s.rows)
    for (auto& x : row)
      if (hidden(rng)) x = -1;
  return s;
}

double largest_table_error(const BayesNet& a, const BayesNet& b) {
  double worst = 0;
  for (std::size_t f = 0; f < a.graph().num_factors(); ++f)
    for (std::size_t k = 0; k < a.graph().factor(f).size(); ++k)
      worst = std::max(
          worst, std::abs(std::exp(a.graph().factor(f)[k]) - std::exp(b.graph().factor(f)[k])));
  return worst;
}

// ln P(data) by enumerating every completion of every sample.
double enumerated_log_likelihood(const BayesNet& net, const Samples& data) {
  double total = 0;
  for (const auto& row : data.rows) {
    double p = 0;
    test_support::for_each_state(net.graph().cards(), [&](const std::vector<int>& x) {
      for (std::size_t c = 0; c < row.size(); ++c)
        if (row[c] >= 0 && x[std::size_t(data.columns[c])] != row[c]) return;
      p += std::exp(net.graph().log_score(x));
    });
    total += std::log(p);
  }
  return total;
}

}  // namespace

TEST(Em, CompleteDataGivesTheCountsInOneStep) {
  std::mt19937 rng(1);
  const BayesNet truth = random_net(5, rng);
  const Samples data = complete_samples(truth, 3000, 2);
  for (double alpha : {0.0, 2.5}) {
    EmOptions options;
    options.pseudo_count = alpha;
    const EmResult r = learn_em(truth.with_uniform_tables(), data, options);
    EXPECT_TRUE(r.converged);
    // The first step counts; the second changes nothing, which is how EM sees it is done.
    EXPECT_EQ(r.iterations, 2u);
    EXPECT_EQ(r.objective[2], r.objective[1]);
    // theta(x | u) = (N(x, u) + alpha) / (N(u) + K alpha), counted here independently.
    for (int v = 0; v < 5; ++v) {
      const std::size_t f = truth.cpt_of(v);
      const TableFactor& learned = r.net.graph().factor(f);
      std::vector<double> n_xu(learned.size(), 0.0);
      for (const auto& x : data.rows) {
        std::vector<int> states;
        for (const Var& s : learned.scope()) states.push_back(x[std::size_t(s.id)]);
        n_xu[learned.index_of(states)] += 1;
      }
      for (std::size_t i = 0; i < learned.size(); ++i) {
        auto states = learned.states_of(i);
        double n_u = 0;
        const int card = truth.graph().card(v);
        for (int k = 0; k < card; ++k) {
          for (std::size_t j = 0; j < states.size(); ++j)
            if (learned.scope()[j].id == v) states[j] = k;
          n_u += n_xu[learned.index_of(states)];
        }
        EXPECT_NEAR(std::exp(learned[i]), (n_xu[i] + alpha) / (n_u + card * alpha), 1e-12)
            << "variable " << v << " entry " << i << " alpha " << alpha;
      }
    }
  }
}

TEST(Em, LikelihoodIsExactAndTheObjectiveNeverDecreases) {
  for (unsigned seed = 0; seed < 6; ++seed) {
    std::mt19937 rng(100 + seed);
    const BayesNet truth = random_net(6, rng);
    const Samples data = hide(complete_samples(truth, 400, seed), 0.3, rng);
    EmOptions options;
    options.pseudo_count = seed % 2 ? 0.0 : 1.0;
    options.max_iterations = 25;
    options.tolerance = 0;
    const EmResult r = learn_em(truth.with_uniform_tables(), data, options);
    ASSERT_EQ(r.objective.size(), r.iterations + 1);
    ASSERT_EQ(r.log_likelihood.size(), r.iterations + 1);
    for (std::size_t t = 1; t < r.objective.size(); ++t)
      // Each step's gain is >= 0 in exact arithmetic; rounding of a sum of ~2,400 logs is
      // ~1e-12 relative.
      EXPECT_GE(r.objective[t], r.objective[t - 1] - 1e-10 * std::abs(r.objective[t - 1]))
          << "seed " << seed << " step " << t;
    EXPECT_GT(r.objective.back(), r.objective.front());
    EXPECT_NEAR(r.log_likelihood.back(), enumerated_log_likelihood(r.net, data),
                1e-9 * std::abs(r.log_likelihood.back()))
        << "seed " << seed;
  }
}

TEST(Em, AHiddenVariableKeepsTheObjectiveClimbingAndTheLikelihoodExact) {
  // Variable 0 has no column at all (a latent cause): its table is learned from the others.
  std::mt19937 rng(77);
  const BayesNet truth = random_net(5, rng);
  Samples data = complete_samples(truth, 300, 6);
  data.columns.erase(data.columns.begin());
  for (auto& row : data.rows) row.erase(row.begin());
  EmOptions options;
  options.max_iterations = 30;
  options.tolerance = 0;
  const EmResult r = learn_em(truth.with_uniform_tables(), data, options);
  for (std::size_t t = 1; t < r.objective.size(); ++t)
    EXPECT_GE(r.objective[t], r.objective[t - 1] - 1e-10 * std::abs(r.objective[t - 1])) << t;
  EXPECT_NEAR(r.log_likelihood.back(), enumerated_log_likelihood(r.net, data),
              1e-9 * std::abs(r.log_likelihood.back()));
}

TEST(Em, RecoversTheTablesThatDrewTheData) {
  std::mt19937 rng(5);
  const BayesNet truth = random_net(6, rng);
  // Complete data: the error falls as samples grow (about as 1 / sqrt(n)).
  double small_error = 0, large_error = 0;
  {
    const EmResult small = learn_em(truth.with_uniform_tables(), complete_samples(truth, 500, 1));
    const EmResult large = learn_em(truth.with_uniform_tables(), complete_samples(truth, 50000, 1));
    small_error = largest_table_error(small.net, truth);
    large_error = largest_table_error(large.net, truth);
  }
  EXPECT_LT(large_error, 0.5 * small_error);
  EXPECT_LT(large_error, 0.03);
  // A fifth of the cells missing at random: EM from uniform tables still gets there.
  const Samples missing = hide(complete_samples(truth, 50000, 2), 0.2, rng);
  const EmResult r = learn_em(truth.with_uniform_tables(), missing);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(largest_table_error(r.net, truth), 0.04);
}

TEST(Em, SameTablesWithOneAndTwoThreads) {
  std::mt19937 rng(9);
  const BayesNet truth = random_net(6, rng);
  const Samples data = hide(complete_samples(truth, 2000, 3), 0.25, rng);
  EmOptions options;
  options.max_iterations = 5;
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const EmResult one = learn_em(truth.with_uniform_tables(), data, options);
  omp_set_num_threads(2);
  const EmResult two = learn_em(truth.with_uniform_tables(), data, options);
  omp_set_num_threads(threads);
  EXPECT_EQ(one.objective, two.objective);
  for (std::size_t f = 0; f < truth.graph().num_factors(); ++f) {
    const auto a = one.net.graph().factor(f).log_values(),
               b = two.net.graph().factor(f).log_values();
    EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin())) << "factor " << f;
  }
}

TEST(Em, BadDataAndImpossibleSamplesAreClearErrors) {
  std::mt19937 rng(4);
  const BayesNet net = random_net(3, rng);
  auto expect_evidence_error = [&](const Samples& data, const BayesNet& start, double alpha,
                                   const std::string& part) {
    EmOptions options;
    options.pseudo_count = alpha;
    try {
      learn_em(start, data, options);
      ADD_FAILURE() << "accepted";
    } catch (const EvidenceError& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expect_evidence_error({{0, 7}, {{0, 0}}}, net, 1.0, "column for variable 7");
  expect_evidence_error({{0, 0}, {{0, 0}}}, net, 1.0, "two columns for variable 0");
  expect_evidence_error({{0}, {{0}, {5}}}, net, 1.0,
                        "sample 1 (from 0) gives variable 0 the state 5");
  // A start that gives a sample probability zero has no expected counts to take.
  std::vector<TableFactor> tables(net.graph().factors().begin(), net.graph().factors().end());
  const std::size_t f = net.cpt_of(0);
  auto values = tables[f].log_values();
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = i == 0 ? 0.0 : -INFINITY;
  ASSERT_EQ(tables[f].scope().size(), 1u) << "variable 0 has no parents";
  const BayesNet zero = net.with_tables(std::move(tables));
  Samples data{{0}, {{0}, {1}}};
  {
    for (double alpha : {0.0, 1.0})
      expect_evidence_error(data, zero, alpha,
                            "sample 1 (from 0) has probability zero under the starting");
    EXPECT_NO_THROW(learn_em(zero.with_uniform_tables(), data));
  }
  EmOptions negative;
  negative.pseudo_count = -1.0;
  EXPECT_THROW(learn_em(net, {{0}, {}}, negative), Error);
}
