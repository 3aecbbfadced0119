#include "pgm/infer/junction_tree.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <sstream>
#include <string>

#include "../log_math.hpp"
#include "clique_tree.hpp"
#include "elimination_order.hpp"
#include "pgm/error.hpp"
#include "result_util.hpp"
#include "table_ops.hpp"
#include "tree_propagation.hpp"

// Exact inference: evidence and single-state variables are taken out of the factors, the rest is
// planned into a clique tree (the cheapest of a few greedy orders) and solved by two passes of
// message passing (tree_propagation.hpp).

namespace pgm {

using detail::CliqueTree;
using detail::kNegInf;

namespace {

// ---- The model with evidence and single-state variables taken out ----------------------------

struct ReducedModel {
  std::vector<int> fixed;       // per model variable: its state, or -1 when it is free
  std::vector<int> free_vars;   // model ids of the free variables; a vertex is an index here
  std::vector<int> free_cards;  // domain size of each vertex
  std::vector<int> vertex_of;   // model id -> vertex, or -1
  std::vector<const TableFactor*> factors;  // over free variables only, none without variables
  std::vector<std::ptrdiff_t> source;       // per entry of `factors`: the graph's factor, or -1
  std::deque<TableFactor> owned;            // reduced copies and likelihoods `factors` points to
  double log_constant = 0.0;  // factors left without variables, likelihoods of fixed variables
};

ReducedModel reduce_model(const FactorGraph& graph, const Evidence& evidence) {
  evidence.validate(graph.cards());
  const std::size_t n = graph.num_vars();
  ReducedModel m;
  m.fixed.assign(n, -1);
  for (const auto& [var, state] : evidence.hard()) m.fixed[std::size_t(var)] = state;
  m.vertex_of.assign(n, -1);
  for (std::size_t v = 0; v < n; ++v) {
    if (graph.card(int(v)) == 1 && m.fixed[v] < 0) m.fixed[v] = 0;
    if (m.fixed[v] >= 0) continue;
    m.vertex_of[v] = int(m.free_vars.size());
    m.free_vars.push_back(int(v));
    m.free_cards.push_back(graph.card(int(v)));
  }
  for (std::size_t f = 0; f < graph.num_factors(); ++f) {
    const TableFactor& factor = graph.factor(f);
    for (double x : factor.log_values())
      if (std::isnan(x) || x == std::numeric_limits<double>::infinity())
        throw ModelError("factor " + std::to_string(f) +
                         " has a NaN or infinite value (log values must be below +inf)");
    bool touches_fixed = false;
    for (const Var& v : factor.scope()) touches_fixed |= m.fixed[std::size_t(v.id)] >= 0;
    if (!touches_fixed && !factor.scope().empty()) {
      m.factors.push_back(&factor);
      m.source.push_back(std::ptrdiff_t(f));
      continue;
    }
    TableFactor reduced = factor;
    for (const Var& v : factor.scope())
      if (m.fixed[std::size_t(v.id)] >= 0)
        reduced = reduced.reduce(v.id, m.fixed[std::size_t(v.id)]);
    if (reduced.scope().empty()) {
      m.log_constant += reduced[0];
      continue;
    }
    m.owned.push_back(std::move(reduced));
    m.factors.push_back(&m.owned.back());
    m.source.push_back(std::ptrdiff_t(f));
  }
  for (const auto& [var, log_likelihood] : evidence.soft()) {
    const int state = m.fixed[std::size_t(var)];
    if (state >= 0) {
      m.log_constant += log_likelihood[std::size_t(state)];
      continue;
    }
    m.owned.emplace_back(VarSet{graph.var(var)}, log_likelihood);
    m.factors.push_back(&m.owned.back());
    m.source.push_back(-1);
  }
  return m;
}

// ---- Planning -----------------------------------------------------------------------------------

// Whether tree `a` is cheaper than `b`: fewer table entries in all, then a smaller largest one
// (the run time follows the total; memory, the largest).
bool cheaper(const CliqueTree& a, const CliqueTree& b) {
  return std::pair(a.total_states, a.largest_states) < std::pair(b.total_states, b.largest_states);
}

// The clique tree of the cheapest of several greedy orders: min-fill, weighted min-fill and
// min-weight, then min-fill and weighted min-fill with random tie-breaks. The random tries get a
// budget of about a tenth of the time the best deterministic tree would take to propagate (a
// unit of heuristic work costs ~6 ns, a table entry ~15 ns), and they often find a tree several
// times cheaper (3.5 times on Promedas_70, 1.9 times on the width-23 Grids). The number of tries
// is fixed before they run, and each is seeded, so the plan depends neither on timing nor on the
// number of threads.
CliqueTree plan_tree(const ReducedModel& m) {
  std::vector<std::vector<int>> scopes;
  scopes.reserve(m.factors.size());
  for (const TableFactor* f : m.factors) {
    std::vector<int> s;
    for (const Var& v : f->scope()) s.push_back(m.vertex_of[std::size_t(v.id)]);
    scopes.push_back(std::move(s));
  }
  const auto graph = detail::make_interaction_graph(m.free_cards, scopes);
  using detail::EliminationHeuristic;
  CliqueTree best;
  std::size_t work = 0;
  bool first = true;
  for (auto h : {EliminationHeuristic::MinFill, EliminationHeuristic::WeightedMinFill,
                 EliminationHeuristic::MinWeight}) {
    const auto e = detail::eliminate_greedily(graph, h);
    if (first) work = std::max<std::size_t>(e.work, 1);
    CliqueTree t = detail::make_clique_tree(e, m.free_cards);
    if (first || cheaper(t, best)) best = std::move(t);
    first = false;
  }
  // No search for trees that no machine could hold anyway (2^40 entries are 8 TiB): a search
  // gains a few times, not orders of magnitude, and eliminating a dense graph is itself slow.
  constexpr std::size_t kMaxTries = 64, kHopeless = std::size_t{1} << 40;
  const std::size_t tries =
      best.total_states > kHopeless ? 0 : std::min(kMaxTries, best.total_states / 4 / work);
  std::vector<CliqueTree> found(tries);
#pragma omp parallel for schedule(dynamic) if (tries > 1)
  for (std::size_t i = 0; i < tries; ++i) {
    const auto h =
        i % 2 == 0 ? EliminationHeuristic::MinFill : EliminationHeuristic::WeightedMinFill;
    found[i] = detail::make_clique_tree(
        detail::eliminate_greedily(graph, h, static_cast<unsigned>(i / 2 + 1)), m.free_cards);
  }
  for (auto& t : found)
    if (cheaper(t, best)) best = std::move(t);
  return best;
}

JunctionTreePlan describe(const ReducedModel& m, const CliqueTree& t) {
  JunctionTreePlan plan;
  for (std::size_t v = 0; v < m.fixed.size(); ++v)
    if (m.fixed[v] >= 0) plan.elimination_order.push_back(int(v));
  for (int vertex : t.vertex) plan.elimination_order.push_back(m.free_vars[std::size_t(vertex)]);
  plan.width = t.width;
  plan.largest_clique_states = t.largest_states;
  plan.total_states = t.total_states;
  return plan;
}

// "1024 bytes", "134217728 bytes = 128 MiB", "3.5 GiB" (beyond 64 bits).
std::string bytes_text(double bytes) {
  std::ostringstream os;
  if (bytes < 1.8e19) os << std::size_t(bytes) << " bytes";
  os.precision(3);
  const char* sep = bytes < 1.8e19 ? " = " : "";
  if (bytes >= double(1ull << 30))
    os << sep << bytes / double(1ull << 30) << " GiB";
  else if (bytes >= double(1ull << 20))
    os << sep << bytes / double(1ull << 20) << " MiB";
  return os.str();
}

std::string entries_text(std::size_t states) {
  return states == std::numeric_limits<std::size_t>::max() ? "more than 1.8e19"
                                                           : std::to_string(states);
}

// Refuses, before any table exists, a tree whose tables would not fit the budget.
void check_budget(const CliqueTree& t, const JunctionTreeOptions& options) {
  constexpr std::size_t kEntry = sizeof(double);
  for (const auto& c : t.cliques) {
    if (c.states != t.largest_states) continue;
    if (c.states <= options.max_clique_bytes / kEntry) break;
    throw MemoryBudgetError(
        "the junction tree needs a clique of " + std::to_string(c.vars.size()) +
        " variables with " + entries_text(c.states) + " entries (" +
        bytes_text(double(c.states) * kEntry) + "), over the budget of " +
        bytes_text(double(options.max_clique_bytes)) +
        " per clique (JunctionTreeOptions::max_clique_bytes; the elimination width is " +
        std::to_string(t.width) + ")");
  }
  if (t.total_states > options.max_total_bytes / kEntry)
    throw MemoryBudgetError(
        "the junction tree's " + std::to_string(t.cliques.size()) + " clique tables need " +
        entries_text(t.total_states) + " entries (" + bytes_text(double(t.total_states) * kEntry) +
        ") together, over the budget of " + bytes_text(double(options.max_total_bytes)) +
        " (JunctionTreeOptions::max_total_bytes)");
}

// The reduced factors as tables over ranks (the tree's names for the free variables).
std::vector<detail::RankedTable> ranked_factors(const ReducedModel& m, const CliqueTree& t) {
  std::vector<int> rank_of_vertex(t.vertex.size());
  for (std::size_t r = 0; r < t.vertex.size(); ++r)
    rank_of_vertex[std::size_t(t.vertex[r])] = int(r);
  std::vector<detail::RankedTable> out;
  out.reserve(m.factors.size());
  for (const TableFactor* f : m.factors) {
    // A TableFactor is row-major over its scope sorted by variable id.
    std::vector<std::size_t> extent;
    for (const Var& v : f->scope()) extent.push_back(std::size_t(v.card));
    const auto stride = detail::row_major_strides(extent);
    std::vector<std::pair<int, std::size_t>> dims;
    for (std::size_t j = 0; j < f->scope().size(); ++j)
      dims.emplace_back(rank_of_vertex[std::size_t(m.vertex_of[std::size_t(f->scope()[j].id)])],
                        stride[j]);
    std::sort(dims.begin(), dims.end());
    detail::RankedTable r;
    for (const auto& [rank, s] : dims) {
      r.vars.push_back(rank);
      r.stride.push_back(s);
    }
    r.values = f->log_values();
    out.push_back(std::move(r));
  }
  return out;
}

// Each graph factor's distribution, in its own layout, from the marginals of the reduced
// factors (over their free variables, in their own layout): a fixed variable is an indicator.
std::vector<std::vector<double>> factor_beliefs(const FactorGraph& graph, const ReducedModel& m,
                                                std::vector<std::vector<double>> reduced) {
  std::vector<std::vector<double>> out(graph.num_factors());
  std::vector<std::ptrdiff_t> reduced_of(graph.num_factors(), -1);
  for (std::size_t i = 0; i < m.source.size(); ++i)
    if (m.source[i] >= 0) reduced_of[std::size_t(m.source[i])] = std::ptrdiff_t(i);
  for (std::size_t f = 0; f < graph.num_factors(); ++f) {
    const TableFactor& factor = graph.factor(f);
    const std::ptrdiff_t r = reduced_of[f];
    std::vector<double> free;
    if (r >= 0)
      free = detail::normalised_exp(reduced[std::size_t(r)]);
    else
      free = {1.0};  // every variable fixed (or none at all)
    // The reduced layout keeps the free variables' order, row-major: walk the full table with
    // an odometer, last variable fastest, and track the offset into the free table.
    const auto& scope = factor.scope();
    std::vector<std::size_t> free_stride(scope.size(), 0);
    for (std::size_t j = scope.size(), s = 1; j-- > 0;)
      if (m.fixed[std::size_t(scope[j].id)] < 0) {
        free_stride[j] = s;
        s *= std::size_t(scope[j].card);
      }
    auto& belief = out[f];
    belief.assign(factor.size(), 0.0);
    std::vector<int> digit(scope.size(), 0);
    for (std::size_t i = 0; i < factor.size(); ++i) {
      std::size_t offset = 0;
      bool consistent = true;
      for (std::size_t j = 0; j < scope.size(); ++j) {
        const int fixed = m.fixed[std::size_t(scope[j].id)];
        if (fixed >= 0)
          consistent &= digit[j] == fixed;
        else
          offset += std::size_t(digit[j]) * free_stride[j];
      }
      if (consistent) belief[i] = free[offset];
      for (std::size_t j = scope.size(); j-- > 0;) {
        if (++digit[j] < scope[j].card) break;
        digit[j] = 0;
      }
    }
  }
  return out;
}

}  // namespace

JunctionTreePlan plan_junction_tree(const FactorGraph& graph, const Evidence& evidence) {
  const ReducedModel m = reduce_model(graph, evidence);
  return describe(m, plan_tree(m));
}

InferenceResult junction_tree(const FactorGraph& graph, const Evidence& evidence, Semiring semiring,
                              const JunctionTreeOptions& options) {
  const ReducedModel m = reduce_model(graph, evidence);
  const CliqueTree tree = plan_tree(m);
  check_budget(tree, options);
  if (m.log_constant == kNegInf) detail::throw_zero_probability(evidence);

  const auto factors = ranked_factors(m, tree);
  detail::TreePropagation propagation(tree, semiring, factors);
  const double log_z = m.log_constant + propagation.collect();
  if (!(log_z > kNegInf)) detail::throw_zero_probability(evidence);
  auto marginals = propagation.distribute(options.factor_beliefs);

  InferenceResult r;
  r.semiring = semiring;
  r.algorithm = "junction_tree";
  r.exact = true;
  r.log_z = log_z;
  const std::size_t n = graph.num_vars();
  r.beliefs.resize(n);
  if (semiring == Semiring::Max) r.map.assign(n, 0);
  for (std::size_t v = 0; v < n; ++v)
    if (m.fixed[v] >= 0) {
      r.beliefs[v].assign(std::size_t(graph.card(int(v))), 0.0);
      r.beliefs[v][std::size_t(m.fixed[v])] = 1.0;
      if (semiring == Semiring::Max) r.map[v] = m.fixed[v];
    }
  for (std::size_t k = 0; k < tree.vertex.size(); ++k) {
    const auto v = std::size_t(m.free_vars[std::size_t(tree.vertex[k])]);
    r.beliefs[v] = detail::normalised_exp(marginals.log_beliefs[k]);
    if (semiring == Semiring::Max) r.map[v] = marginals.map[k];
  }
  if (options.factor_beliefs)
    r.factor_beliefs = factor_beliefs(graph, m, std::move(marginals.factor_log_beliefs));
  r.kernels["junction_tree_message"] = 2 * (tree.cliques.size() - [&] {
                                         std::size_t roots = 0;
                                         for (const auto& c : tree.cliques) roots += c.parent < 0;
                                         return roots;
                                       }());
  return r;
}

}  // namespace pgm
