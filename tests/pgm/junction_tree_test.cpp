#include "pgm/infer/junction_tree.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>

#include "enumerate.hpp"
#include "infer/log_kernels.hpp"
#include "infer/table_ops.hpp"
#include "pgm/error.hpp"
#include "pgm/infer/brute_force.hpp"
#include "pgm/io/libdai_fg.hpp"
#include "pgm/io/uai.hpp"
#include "test_support.hpp"

using namespace pgm;

namespace {

constexpr double kNegInf = -INFINITY;

// ---- Random models ------------------------------------------------------------------------------

struct ModelSpec {
  int vars = 8;
  int max_card = 3;
  int factors = 12;
  int components = 1;        // variables are split among this many disconnected groups
  double zero_share = 0.15;  // share of exact zeros in the tables
  bool ties = false;         // tables of 1s and 2s only: many assignments score the same
  double hard_share = 0.15, soft_share = 0.15;
};

struct Problem {
  FactorGraph graph;
  Evidence evidence;
};

Problem random_problem(const ModelSpec& spec, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-2.0, 2.0), coin(0.0, 1.0);
  std::vector<int> cards(std::size_t(spec.vars));
  for (auto& c : cards) c = coin(rng) < 0.1 ? 1 : 2 + int(rng() % unsigned(spec.max_card - 1));
  Problem p{FactorGraph(cards), {}};
  std::vector<std::vector<int>> groups(std::size_t(spec.components));
  for (int v = 0; v < spec.vars; ++v) groups[std::size_t(v % spec.components)].push_back(v);
  for (int f = 0; f < spec.factors; ++f) {
    const auto& g = groups[std::size_t(f % spec.components)];
    const int arity = 1 + int(rng() % 3);
    std::vector<Var> scope;
    for (int k = 0; k < arity; ++k) {
      const int v = g[rng() % g.size()];
      scope.push_back({v, cards[std::size_t(v)]});
    }
    const VarSet s(scope);  // duplicates collapse: arity may end up smaller
    std::vector<double> t(s.states());
    for (auto& x : t) {
      if (spec.ties)
        x = rng() % 2 ? 0.0 : std::log(2.0);
      else
        x = coin(rng) < spec.zero_share ? kNegInf : u(rng);
    }
    p.graph.add_factor(TableFactor(s, std::move(t)));
  }
  if (rng() % 3 == 0) p.graph.add_factor(TableFactor(VarSet{}, std::vector<double>{0.7}));
  for (int v = 0; v < spec.vars; ++v) {
    const double r = coin(rng);
    const int card = cards[std::size_t(v)];
    if (r < spec.hard_share) {
      p.evidence.observe(v, int(rng() % unsigned(card)));
    } else if (r < spec.hard_share + spec.soft_share) {
      std::vector<double> l(static_cast<std::size_t>(card));
      for (auto& x : l) x = coin(rng) < 0.2 ? 0.0 : coin(rng);
      l[rng() % l.size()] = 0.5;  // never all zero
      p.evidence.set_likelihood(v, l);
    }
  }
  return p;
}

// A band of binary variables, each joined to the next `band` ones, with pendant variables hung
// on some of them: cliques of band + 1 variables, many small children.
Problem band_problem(int n, int band, int pendants, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), coin(0.0, 1.0);
  Problem p{FactorGraph(std::vector<int>(std::size_t(n + pendants), 2)), {}};
  auto table = [&](std::size_t size) {
    std::vector<double> t(size);
    for (auto& x : t) x = coin(rng) < 0.01 ? kNegInf : u(rng);  // more zeros zero the model
    return t;
  };
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j <= std::min(n - 1, i + band); ++j)
      p.graph.add_factor(TableFactor(VarSet{{i, 2}, {j, 2}}, table(4)));
  for (int k = 0; k < pendants; ++k) {
    const int v = n + k, anchor = int(rng() % unsigned(n));
    p.graph.add_factor(TableFactor(VarSet{{anchor, 2}, {v, 2}}, table(4)));
  }
  const std::vector<double> likelihood{0.3, 0.9};
  p.evidence.set_likelihood(n + pendants - 1, likelihood);
  return p;
}

double map_score(const Problem& p, const std::vector<int>& map) {
  double s = p.graph.log_score(map);
  for (const auto& [var, log] : p.evidence.soft()) s += log[std::size_t(map[std::size_t(var)])];
  return s;
}

// log Z and MAP scores are sums of up to ~50 logs of magnitude ~2: 1e-9 relative is far above
// rounding (~1e-14) and far below any real error.
void expect_close_log(double actual, double expected, const std::string& what) {
  if (std::isinf(expected)) {
    EXPECT_EQ(actual, expected) << what;
    return;
  }
  EXPECT_NEAR(actual, expected, 1e-9 * std::max(1.0, std::abs(expected))) << what;
}

// Each factor's (max-)marginal by enumerating every joint state, normalised.
std::vector<std::vector<double>> enumerated_factor_beliefs(const Problem& p, Semiring s) {
  std::vector<std::vector<double>> out;
  for (const auto& f : p.graph.factors()) out.emplace_back(f.size(), 0.0);
  test_support::for_each_state(p.graph.cards(), [&](const std::vector<int>& x) {
    for (const auto& [var, state] : p.evidence.hard())
      if (x[std::size_t(var)] != state) return;
    double w = std::exp(map_score(p, x));
    for (std::size_t f = 0; f < out.size(); ++f) {
      double& cell = out[f][p.graph.factor(f).index_of([&] {
        std::vector<int> states;
        for (const Var& v : p.graph.factor(f).scope()) states.push_back(x[std::size_t(v.id)]);
        return states;
      }())];
      cell = s == Semiring::Sum ? cell + w : std::max(cell, w);
    }
  });
  for (auto& b : out) {
    double total = 0.0;
    for (double x : b) total += x;
    for (double& x : b) x /= total;
  }
  return out;
}

// Compares the junction tree with brute force on one problem, both semirings.
void expect_matches_brute_force(const Problem& p, const std::string& name) {
  for (Semiring s : {Semiring::Sum, Semiring::Max}) {
    const std::string what = name + (s == Semiring::Sum ? " sum" : " max");
    InferenceResult expected;
    try {
      expected = brute_force(p.graph, p.evidence, s);
    } catch (const EvidenceError&) {
      EXPECT_THROW(junction_tree(p.graph, p.evidence, s), EvidenceError) << what;
      continue;
    } catch (const ModelError&) {
      EXPECT_THROW(junction_tree(p.graph, p.evidence, s), ModelError) << what;
      continue;
    }
    const InferenceResult r = junction_tree(p.graph, p.evidence, s);
    EXPECT_TRUE(r.exact);
    EXPECT_EQ(r.algorithm, "junction_tree");
    EXPECT_EQ(r.semiring, s);
    expect_close_log(r.log_z, expected.log_z, what + " log_z");
    ASSERT_EQ(r.beliefs.size(), p.graph.num_vars()) << what;
    for (std::size_t v = 0; v < p.graph.num_vars(); ++v) {
      ASSERT_EQ(r.beliefs[v].size(), std::size_t(p.graph.card(int(v)))) << what;
      for (std::size_t k = 0; k < r.beliefs[v].size(); ++k)
        // Beliefs are probabilities computed from the same exact sums: 1e-9 absolute.
        EXPECT_NEAR(r.beliefs[v][k], expected.beliefs[v][k], 1e-9)
            << what << " belief of " << v << " state " << k;
    }
    EXPECT_TRUE(r.factor_beliefs.empty()) << what;
    JunctionTreeOptions with_factors;
    with_factors.factor_beliefs = true;
    const auto factors = junction_tree(p.graph, p.evidence, s, with_factors).factor_beliefs;
    const auto expected_factors = enumerated_factor_beliefs(p, s);
    ASSERT_EQ(factors.size(), p.graph.num_factors()) << what;
    for (std::size_t f = 0; f < factors.size(); ++f) {
      ASSERT_EQ(factors[f].size(), expected_factors[f].size()) << what << " factor " << f;
      for (std::size_t k = 0; k < factors[f].size(); ++k)
        EXPECT_NEAR(factors[f][k], expected_factors[f][k], 1e-9) << what << " factor " << f;
    }
    if (s == Semiring::Max) {
      ASSERT_EQ(r.map.size(), p.graph.num_vars()) << what;
      for (const auto& [var, state] : p.evidence.hard()) EXPECT_EQ(r.map[std::size_t(var)], state);
      // Compare scores, not assignments: ties exist.
      expect_close_log(map_score(p, r.map), expected.log_z, what + " MAP score");
      expect_close_log(map_score(p, r.map), r.log_z, what + " MAP score vs log_z");
    }
  }
}

// Offset, in a table with the given strides, of every entry of a table with these extents, in
// row-major order: an independent enumeration to check the kernels against.
std::vector<std::size_t> offsets(const std::vector<std::size_t>& extent,
                                 const std::vector<std::size_t>& stride) {
  std::size_t n = 1;
  for (auto e : extent) n *= e;
  std::vector<std::size_t> out(n), i(extent.size(), 0);
  for (std::size_t k = 0; k < n; ++k) {
    std::size_t o = 0;
    for (std::size_t d = 0; d < extent.size(); ++d) o += i[d] * stride[d];
    out[k] = o;
    for (std::size_t d = extent.size(); d-- > 0;) {
      if (++i[d] < extent[d]) break;
      i[d] = 0;
    }
  }
  return out;
}

}  // namespace

// ---- Kernels ------------------------------------------------------------------------------------

TEST(JunctionTreeKernels, ExpMatchesStdExp) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-707.0, 0.0), small(-1.0, 0.0);
  double worst = 0.0;
  for (int k = 0; k < 200000; ++k) {
    const double x = k % 2 ? u(rng) : small(rng);
    const double e = std::exp(x);
    worst = std::max(worst, std::abs(detail::exp_nonpositive(x) - e) / e);
  }
  EXPECT_LT(worst, 4.5e-16);  // about 2 ulp
  EXPECT_EQ(detail::exp_nonpositive(0.0), 1.0);
  EXPECT_EQ(detail::exp_nonpositive(-708.0), 0.0);
  EXPECT_EQ(detail::exp_nonpositive(kNegInf), 0.0);
  EXPECT_EQ(detail::exp_nonpositive(NAN), 0.0);
  const std::vector<double> x{-1.0, -2.0, kNegInf, -0.5, 0.0, -3.0, -4.0, -5.0, -6.0, -7.0};
  double s = 0.0;
  for (double v : x) s += std::exp(v);
  EXPECT_NEAR(detail::run_sum_exp(x.data(), 0.0, x.size()), s, 1e-15 * s);
  EXPECT_EQ(detail::run_max(x.data(), x.size()), 0.0);
}

TEST(JunctionTreeKernels, BroadcastMarginalArgmaxMatchEnumeration) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-3.0, 3.0), coin(0.0, 1.0);
  // Small random shapes, and two big ones (2^18 entries) that take the threaded paths.
  for (int trial = 0; trial < 60; ++trial) {
    const bool big = trial == 29 || trial == 59;
    std::vector<std::size_t> extent;
    const int dims = big ? 18 : 1 + int(rng() % 6);
    for (int d = 0; d < dims; ++d) extent.push_back(big ? 2 : 1 + rng() % 4);
    std::size_t n = 1;
    for (auto e : extent) n *= e;
    std::vector<double> table(n);
    for (auto& x : table) x = coin(rng) < 0.2 ? kNegInf : u(rng);
    // A sub-table over a random subset, laid out in a random order (as a factor may be).
    std::vector<std::size_t> kept;
    for (int d = 0; d < dims; ++d)
      if (coin(rng) < (trial == 59 ? 0.1 : 0.5)) kept.push_back(std::size_t(d));
    std::vector<std::size_t> order = kept;
    std::shuffle(order.begin(), order.end(), rng);
    std::vector<std::size_t> sub_stride(extent.size(), 0);
    std::size_t sub_n = 1;
    for (std::size_t k = order.size(); k-- > 0;) {
      sub_stride[order[k]] = sub_n;
      sub_n *= extent[order[k]];
    }
    const auto sub_of = offsets(extent, sub_stride);
    std::vector<double> small(sub_n);
    for (auto& x : small) x = coin(rng) < 0.2 ? kNegInf : u(rng);
    std::vector<double> sum = table;
    detail::add_broadcast(sum, extent, sub_stride, small);
    for (std::size_t k = 0; k < n; ++k) ASSERT_EQ(sum[k], table[k] + small[sub_of[k]]);
    // Marginals onto the subset, laid out in the table's own order.
    std::vector<std::size_t> out_stride(extent.size(), 0);
    std::size_t out_n = 1;
    for (std::size_t k = kept.size(); k-- > 0;) {
      out_stride[kept[k]] = out_n;
      out_n *= extent[kept[k]];
    }
    const auto out_of = offsets(extent, out_stride);
    for (Semiring s : {Semiring::Sum, Semiring::Max}) {
      std::vector<double> out(out_n);
      detail::marginalise(table, extent, out_stride, s, out);
      std::vector<double> best(out_n, kNegInf), total(out_n, 0.0);
      for (std::size_t k = 0; k < n; ++k) best[out_of[k]] = std::max(best[out_of[k]], table[k]);
      for (std::size_t k = 0; k < n; ++k)
        if (best[out_of[k]] != kNegInf) total[out_of[k]] += std::exp(table[k] - best[out_of[k]]);
      for (std::size_t o = 0; o < out_n; ++o) {
        const double expect =
            s == Semiring::Max || best[o] == kNegInf ? best[o] : best[o] + std::log(total[o]);
        if (std::isinf(expect))
          ASSERT_EQ(out[o], expect);
        else  // sums of up to 2^18 terms: rounding stays far below 1e-12 relative
          ASSERT_NEAR(out[o], expect, 1e-12 * std::max(1.0, std::abs(expect)));
      }
    }
    // Marginals of every dimension at once, against one marginal at a time.
    for (Semiring s : {Semiring::Sum, Semiring::Max}) {
      const auto all = detail::dimension_marginals(table, extent, s);
      for (std::size_t d = 0; d < extent.size(); d += big ? 5 : 1) {
        std::vector<std::size_t> one(extent.size(), 0);
        one[d] = 1;
        std::vector<double> expect(extent[d]);
        detail::marginalise(table, extent, one, s, expect);
        for (std::size_t k = 0; k < extent[d]; ++k)
          if (std::isinf(expect[k]))
            ASSERT_EQ(all[d][k], expect[k]);
          else
            ASSERT_NEAR(all[d][k], expect[k], 1e-12 * std::max(1.0, std::abs(expect[k])));
      }
    }
    // The best entry with the first dimension fixed, over the others; the first on ties.
    if (dims >= 2) {
      const auto stride = detail::row_major_strides(extent);
      const std::size_t fixed = rng() % extent[0];
      const std::vector<std::size_t> rest_extent(extent.begin() + 1, extent.end());
      const std::vector<std::size_t> rest_stride(stride.begin() + 1, stride.end());
      const auto rest = offsets(rest_extent, rest_stride);
      std::size_t expect = 0;
      double best = kNegInf;
      for (std::size_t k = 0; k < rest.size(); ++k)
        if (table[fixed * stride[0] + rest[k]] > best) {
          best = table[fixed * stride[0] + rest[k]];
          expect = k;
        }
      EXPECT_EQ(detail::restricted_argmax(table, fixed * stride[0], rest_extent, rest_stride),
                expect);
    }
  }
}

// ---- Against brute force ------------------------------------------------------------------------

TEST(JunctionTree, MatchesBruteForceOnRandomLoopyModels) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 60; ++trial) {
    ModelSpec spec;
    spec.vars = 6 + trial % 5;
    spec.factors = 8 + trial % 9;
    spec.max_card = trial % 3 == 0 ? 4 : 3;
    spec.components = 1 + trial % 3;
    spec.zero_share = trial % 4 == 0 ? 0.0 : 0.2;
    expect_matches_brute_force(random_problem(spec, rng), "trial " + std::to_string(trial));
  }
}

TEST(JunctionTree, MatchesBruteForceWithoutEvidenceAndWithManyZeros) {
  std::mt19937 rng(12);
  for (int trial = 0; trial < 30; ++trial) {
    ModelSpec spec;
    spec.vars = 10;
    spec.max_card = 2 + trial % 2;
    spec.factors = 16;
    spec.zero_share = trial % 2 ? 0.0 : 0.45;  // CSP-like: many deterministic entries
    spec.hard_share = spec.soft_share = trial % 3 == 0 ? 0.0 : 0.1;
    expect_matches_brute_force(random_problem(spec, rng), "trial " + std::to_string(trial));
  }
}

TEST(JunctionTree, MapScoreIsOptimalUnderExactTies) {
  std::mt19937 rng(13);
  for (int trial = 0; trial < 20; ++trial) {
    ModelSpec spec;
    spec.ties = true;
    spec.vars = 9;
    spec.factors = 14;
    spec.components = 1 + trial % 2;
    spec.soft_share = 0.0;  // likelihoods would break the ties
    expect_matches_brute_force(random_problem(spec, rng), "ties " + std::to_string(trial));
  }
  // A single factor whose best value is shared by two assignments (libDAI's jtreemapbug).
  FactorGraph g(std::vector<int>{2, 2});
  g.add_factor(TableFactor(VarSet{{0, 2}, {1, 2}},
                           std::vector<double>{0.0, std::log(2.0), std::log(2.0), 0.0}));
  const auto r = junction_tree(g, {}, Semiring::Max);
  EXPECT_NEAR(g.log_score(r.map), std::log(2.0), 1e-15);
  EXPECT_NEAR(r.beliefs[0][0], 0.5, 1e-15);
}

TEST(JunctionTree, HandlesDomainOneVariablesIsolatedVariablesAndConstants) {
  FactorGraph g(std::vector<int>{1, 3, 2, 1, 2});
  g.add_factor(TableFactor(VarSet{{0, 1}, {1, 3}}, std::vector<double>{0.1, -0.4, 1.0}));
  g.add_factor(TableFactor(VarSet{{1, 3}, {3, 1}, {2, 2}},
                           std::vector<double>{0.0, 0.5, kNegInf, 0.2, 0.3, -1.0}));
  g.add_factor(TableFactor(VarSet{}, std::vector<double>{2.5}));  // variable 4 is in no factor
  Evidence e;
  const std::vector<double> l{0.25};
  e.set_likelihood(3, l);  // soft evidence on a one-state variable is a constant
  const Problem p{g, e};
  expect_matches_brute_force(p, "domain one");
  const auto plan = plan_junction_tree(g, e);
  EXPECT_EQ(plan.elimination_order.size(), 5u);
  EXPECT_EQ(plan.width, 1u);  // variables 1 and 2 share a factor; 0 and 3 are gone
}

TEST(JunctionTree, EmptyAndFullyObservedModels) {
  const auto empty = junction_tree(FactorGraph{}, {}, Semiring::Sum);
  EXPECT_EQ(empty.log_z, 0.0);
  EXPECT_TRUE(empty.beliefs.empty());
  FactorGraph g(std::vector<int>{2, 3});
  g.add_factor(
      TableFactor(VarSet{{0, 2}, {1, 3}}, std::vector<double>{0.1, 0.2, 0.3, 0.4, 0.5, 0.6}));
  Evidence all;
  all.observe(0, 1);
  all.observe(1, 2);
  for (Semiring s : {Semiring::Sum, Semiring::Max}) {
    const auto r = junction_tree(g, all, s);
    EXPECT_DOUBLE_EQ(r.log_z, 0.6);
    EXPECT_EQ(r.beliefs[1], (std::vector<double>{0.0, 0.0, 1.0}));
    if (s == Semiring::Max) {
      EXPECT_EQ(r.map, (std::vector<int>{1, 2}));
    }
  }
}

// ---- Plans --------------------------------------------------------------------------------------

TEST(JunctionTree, PlanWidthsOfKnownGraphs) {
  auto pairwise = [](int n, const std::vector<std::pair<int, int>>& edges) {
    FactorGraph g(std::vector<int>(std::size_t(n), 2));
    for (auto [a, b] : edges) g.add_factor(TableFactor(VarSet{{a, 2}, {b, 2}}, 0.0));
    return g;
  };
  std::vector<std::pair<int, int>> chain, cycle, complete, grid;
  for (int i = 0; i + 1 < 8; ++i) chain.emplace_back(i, i + 1);
  cycle = chain;
  cycle.emplace_back(7, 0);
  for (int i = 0; i < 5; ++i)
    for (int j = i + 1; j < 5; ++j) complete.emplace_back(i, j);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      if (c + 1 < 4) grid.emplace_back(4 * r + c, 4 * r + c + 1);
      if (r + 1 < 4) grid.emplace_back(4 * r + c, 4 * r + c + 4);
    }
  EXPECT_EQ(plan_junction_tree(pairwise(8, chain), {}).width, 1u);
  const auto c = plan_junction_tree(pairwise(8, cycle), {});
  EXPECT_EQ(c.width, 2u);
  EXPECT_EQ(c.largest_clique_states, 8u);
  const auto k5 = plan_junction_tree(pairwise(5, complete), {});
  EXPECT_EQ(k5.width, 4u);
  EXPECT_EQ(k5.total_states, 32u);  // one clique: non-maximal elimination cliques are merged
  EXPECT_EQ(plan_junction_tree(pairwise(16, grid), {}).width, 4u);
  // Observing a variable of the cycle leaves a chain.
  Evidence e;
  e.observe(3, 1);
  const auto cut = plan_junction_tree(pairwise(8, cycle), e);
  EXPECT_EQ(cut.width, 1u);
  EXPECT_EQ(cut.elimination_order.size(), 8u);
  EXPECT_EQ(cut.elimination_order.front(), 3);  // evidence goes first
}

// ---- Errors -------------------------------------------------------------------------------------

TEST(JunctionTree, RefusesCliquesOverTheBudgetBeforeAllocating) {
  // A 6 x 6 grid: the largest clique has 7 binary variables, 128 entries, 1024 bytes.
  FactorGraph g(std::vector<int>(36, 2));
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) {
      if (c + 1 < 6) g.add_factor(TableFactor(VarSet{{6 * r + c, 2}, {6 * r + c + 1, 2}}, 0.0));
      if (r + 1 < 6) g.add_factor(TableFactor(VarSet{{6 * r + c, 2}, {6 * r + c + 6, 2}}, 0.0));
    }
  const auto plan = plan_junction_tree(g, {});
  ASSERT_GE(plan.width, 6u);
  JunctionTreeOptions small;
  small.max_clique_bytes = plan.largest_clique_bytes() - 1;
  try {
    junction_tree(g, {}, Semiring::Sum, small);
    FAIL() << "expected MemoryBudgetError";
  } catch (const MemoryBudgetError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(std::to_string(plan.width + 1) + " variables"), std::string::npos) << m;
    EXPECT_NE(m.find(std::to_string(plan.largest_clique_states) + " entries"), std::string::npos)
        << m;
    EXPECT_NE(m.find(std::to_string(plan.largest_clique_bytes()) + " bytes"), std::string::npos)
        << m;
    EXPECT_NE(m.find("max_clique_bytes"), std::string::npos) << m;
  }
  JunctionTreeOptions total;
  total.max_total_bytes = plan.total_bytes() - 1;
  try {
    junction_tree(g, {}, Semiring::Max, total);
    FAIL() << "expected MemoryBudgetError";
  } catch (const MemoryBudgetError& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(plan.total_states) + " entries"),
              std::string::npos)
        << e.what();
  }
  // A clique of 70 binary variables: its size does not even fit 64 bits.
  FactorGraph dense(std::vector<int>(70, 2));
  for (int i = 0; i < 70; ++i)
    for (int j = i + 1; j < 70; ++j) dense.add_factor(TableFactor(VarSet{{i, 2}, {j, 2}}, 0.0));
  EXPECT_THROW(junction_tree(dense, {}, Semiring::Sum), MemoryBudgetError);
  // Exactly at the budget is allowed.
  JunctionTreeOptions exact;
  exact.max_clique_bytes = plan.largest_clique_bytes();
  exact.max_total_bytes = plan.total_bytes();
  EXPECT_NO_THROW(junction_tree(g, {}, Semiring::Sum, exact));
}

TEST(JunctionTree, ZeroProbabilityEvidenceIsAnEvidenceError) {
  FactorGraph g(std::vector<int>{2, 2, 2});
  // x0 = 1 forces x1 = 0; x1 = 0 forces x2 = 0.
  g.add_factor(TableFactor(VarSet{{0, 2}, {1, 2}}, std::vector<double>{0.0, 0.0, 0.0, kNegInf}));
  g.add_factor(TableFactor(VarSet{{1, 2}, {2, 2}}, std::vector<double>{0.0, kNegInf, 0.0, 0.0}));
  g.add_factor(TableFactor(VarSet{{0, 2}, {2, 2}}, std::vector<double>{0.1, 0.2, 0.3, 0.4}));
  Evidence e;
  e.observe(0, 1);
  e.observe(2, 1);
  for (Semiring s : {Semiring::Sum, Semiring::Max})
    EXPECT_THROW(junction_tree(g, e, s), EvidenceError);
  // The same through soft evidence.
  Evidence soft;
  soft.observe(0, 1);
  const std::vector<double> only_one{0.0, 1.0};
  soft.set_likelihood(2, only_one);
  EXPECT_THROW(junction_tree(g, soft, Semiring::Sum), EvidenceError);
  // Evidence out of range.
  Evidence bad;
  bad.observe(1, 2);
  EXPECT_THROW(junction_tree(g, bad, Semiring::Sum), EvidenceError);
  // A model that is zero everywhere, without evidence, is a model error.
  FactorGraph zero(std::vector<int>{2});
  zero.add_factor(TableFactor(VarSet{{0, 2}}, kNegInf));
  EXPECT_THROW(junction_tree(zero, {}, Semiring::Sum), ModelError);
  // NaN in a table.
  FactorGraph nan(std::vector<int>{2});
  nan.add_factor(TableFactor(VarSet{{0, 2}}, std::vector<double>{0.0, NAN}));
  EXPECT_THROW(junction_tree(nan, {}, Semiring::Sum), ModelError);
}

// ---- Determinism --------------------------------------------------------------------------------

TEST(JunctionTree, SameBitsWithOneAndTwoThreads) {
  std::mt19937 rng(14);
  // Two cliques of 2^18 entries (threaded kernels) with 30 small children (bucketed messages,
  // blocked marginals).
  const Problem p = band_problem(19, 17, 30, rng);
  const int before = omp_get_max_threads();
  for (Semiring s : {Semiring::Sum, Semiring::Max}) {
    omp_set_num_threads(1);
    const auto one = junction_tree(p.graph, p.evidence, s);
    omp_set_num_threads(2);
    const auto two = junction_tree(p.graph, p.evidence, s);
    EXPECT_EQ(std::memcmp(&one.log_z, &two.log_z, sizeof(double)), 0);
    EXPECT_EQ(one.map, two.map);
    ASSERT_EQ(one.beliefs.size(), two.beliefs.size());
    for (std::size_t v = 0; v < one.beliefs.size(); ++v)
      for (std::size_t k = 0; k < one.beliefs[v].size(); ++k)
        EXPECT_EQ(std::memcmp(&one.beliefs[v][k], &two.beliefs[v][k], sizeof(double)), 0)
            << "variable " << v;
    if (s == Semiring::Max) expect_close_log(map_score(p, one.map), one.log_z, "band MAP score");
  }
  omp_set_num_threads(before);
}

// ---- UAI reference instances (skipped without the shared data) ----------------------------------

namespace {

// Reference values of an instance from uai/INDEX.tsv (NaN where the column is empty).
struct IndexEntry {
  double log10_z = NAN, log10_map = NAN;
};

IndexEntry index_entry(const std::string& relative) {
  std::ifstream in(test_support::data_file("uai/INDEX.tsv"));
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, '\t')) header.push_back(c);
  }
  const auto column = [&](const std::string& name) {
    return std::size_t(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t z_col = column("local_exact_log10Z"),
                    map_col = column("local_exact_log10MAPvalue");
  while (std::getline(in, line)) {
    std::vector<std::string> cols;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, '\t')) cols.push_back(c);
    if (cols.empty() || cols[0] != relative) continue;
    IndexEntry e;
    if (z_col < cols.size() && !cols[z_col].empty()) e.log10_z = std::stod(cols[z_col]);
    if (map_col < cols.size() && !cols[map_col].empty()) e.log10_map = std::stod(cols[map_col]);
    return e;
  }
  ADD_FAILURE() << relative << " is not in INDEX.tsv";
  return {};
}

void check_instance(const std::string& relative) {
  const auto path = test_support::data_file("uai/" + relative);
  const bool fg = relative.ends_with(".fg");
  Problem p{fg ? read_libdai_fg(path) : read_uai_model(path).graph, {}};
  const auto evid = path.string() + ".evid";
  if (!fg && std::filesystem::exists(evid)) {
    const auto samples = read_uai_evidence(evid, p.graph);
    if (!samples.empty()) p.evidence = samples[0];
  }
  const IndexEntry ref = index_entry(relative);
  const double ln10 = std::log(10.0);

  const auto sum = junction_tree(p.graph, p.evidence, Semiring::Sum);
  // INDEX.tsv values are exact solutions printed with 10 decimals.
  EXPECT_NEAR(sum.log_z / ln10, ref.log10_z, 1e-6) << relative;
  const auto mar_file = path.string() + ".MAR";
  if (std::filesystem::exists(mar_file)) {
    const auto mar = read_uai_result(mar_file);
    ASSERT_EQ(mar.solutions.size(), 1u);
    const auto& expected = mar.solutions[0].marginals;
    ASSERT_EQ(expected.size(), sum.beliefs.size()) << relative;
    double worst = 0.0;
    for (std::size_t v = 0; v < expected.size(); ++v) {
      ASSERT_EQ(expected[v].size(), sum.beliefs[v].size()) << relative << " variable " << v;
      for (std::size_t k = 0; k < expected[v].size(); ++k)
        worst = std::max(worst, std::abs(sum.beliefs[v][k] - expected[v][k]));
    }
    // The .MAR files carry 6 significant digits.
    EXPECT_LT(worst, 1e-5) << relative;
  }

  // The libDAI files' marginals are in LOCAL brute-force references, by label ("MAR <label>
  // <p_0> ...", 12 significant digits); read_libdai_fg names each variable by its label.
  const auto ref_file = path.string() + ".ref.txt";
  if (fg && std::filesystem::exists(ref_file)) {
    std::map<std::string, std::size_t> by_label;
    for (std::size_t v = 0; v < p.graph.num_vars(); ++v) by_label[p.graph.name(int(v))] = v;
    std::ifstream in(ref_file);
    std::string line;
    int checked = 0;
    while (std::getline(in, line)) {
      if (line.rfind("MAR ", 0) != 0) continue;
      std::stringstream ss(line.substr(4));
      std::string label;
      ss >> label;
      ASSERT_TRUE(by_label.count(label)) << relative << " label " << label;
      const auto& belief = sum.beliefs[by_label[label]];
      double x = 0.0;
      for (std::size_t k = 0; ss >> x; ++k) {
        ASSERT_LT(k, belief.size());
        EXPECT_NEAR(belief[k], x, 1e-9) << relative << " label " << label;
      }
      ++checked;
    }
    EXPECT_EQ(checked, int(p.graph.num_vars())) << relative;
  }

  const auto max = junction_tree(p.graph, p.evidence, Semiring::Max);
  EXPECT_NEAR(map_score(p, max.map) / ln10, ref.log10_map, 1e-6) << relative;
  EXPECT_NEAR(max.log_z / ln10, ref.log10_map, 1e-6) << relative;
}

}  // namespace

// Instances that solve in well under a second each (milliseconds to 0.1 s in a release build):
// Promedus (noisy-OR networks with evidence), CSP (many exact zeros), a Grid and a Segmentation,
// the small BAYES models, the spec example and the libDAI corner cases (zeros, a forest, a MAP
// tie). merlin/pedigree1 (domain-1 variables) passes too but takes 13 s under AddressSanitizer.
class JunctionTreeData : public ::testing::TestWithParam<const char*> {};

TEST_P(JunctionTreeData, MatchesReferenceSolutions) {
  const std::string relative = GetParam();
  SKIP_WITHOUT_DATA("uai/" + relative);
  check_instance(relative);
}

INSTANTIATE_TEST_SUITE_P(Uai, JunctionTreeData,
                         ::testing::Values("spec-example/markov.uai", "merlin/ChestClinic.uai",
                                           "merlin/cancer.uai", "uai2014/Promedus_24.uai",
                                           "uai2014/Promedus_26.uai", "uai2014/Promedus_30.uai",
                                           "uai2014/CSP_12.uai", "uai2014/Grids_12.uai",
                                           "uai2014-map/Segmentation_12.uai", "libdai/testfast.fg",
                                           "libdai/zeroes1.fg", "libdai/twofactors.fg",
                                           "libdai/jtreemapbug.fg"),
                         [](const auto& info) {
                           std::string name = info.param;
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });
