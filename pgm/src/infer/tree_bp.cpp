#include "pgm/infer/tree_bp.hpp"

#include <algorithm>
#include <span>
#include <string>

#include "../log_math.hpp"
#include "bp_graph.hpp"
#include "map_pruning.hpp"
#include "pgm/error.hpp"
#include "result_util.hpp"

namespace pgm {

using detail::BPGraph;
using detail::kNegInf;

namespace {

using Node = detail::TreeNode;

InferenceResult run_tree_bp(BPGraph g, const Evidence& evidence, Semiring semiring,
                            const TreeBPOptions& options) {
  if (!detail::is_forest(g))
    throw UnsupportedError(
        "tree BP needs a tree or forest, but the model has a cycle; use the "
        "junction tree or loopy BP");
  const std::size_t nv = g.cards.size();
  if (options.root && (*options.root < 0 || std::size_t(*options.root) >= nv))
    throw ModelError("tree BP root " + std::to_string(*options.root) + " is not a variable");
  if (semiring != Semiring::Max && (options.map_only || options.prune_for_map))
    throw ModelError("tree BP: map_only and prune_for_map need max-product");

  // Breadth-first order of every component, from its root variable.
  std::vector<Node> order;
  std::vector<std::size_t> component_start;
  std::vector<char> seen_var(nv, 0), seen_factor(g.factors.size(), 0);
  std::vector<int> roots;
  if (options.root) roots.push_back(*options.root);
  for (std::size_t v = 0; v < nv; ++v) roots.push_back(int(v));
  for (int r : roots) {
    if (seen_var[std::size_t(r)]) continue;
    component_start.push_back(order.size());
    seen_var[std::size_t(r)] = 1;
    order.push_back({r, -1, -1});
    for (std::size_t i = component_start.back(); i < order.size(); ++i) {
      const Node n = order[i];
      if (n.var >= 0) {
        for (int e : g.var_edges[std::size_t(n.var)]) {
          const int f = g.edge_factor[std::size_t(e)];
          if (e == n.parent_edge || seen_factor[std::size_t(f)]) continue;
          seen_factor[std::size_t(f)] = 1;
          order.push_back({-1, f, e});
        }
      } else {
        for (int e : g.factors[std::size_t(n.factor)].edges) {
          const int v = g.edge_var[std::size_t(e)];
          if (e == n.parent_edge || seen_var[std::size_t(v)]) continue;
          seen_var[std::size_t(v)] = 1;
          order.push_back({v, -1, e});
        }
      }
    }
  }

  const std::size_t pruned = options.prune_for_map ? detail::prune_for_map(g, order) : 0;

  // Messages: f2v[e] (factor to variable) along every edge, v2f[e] (variable to factor) only into
  // tables. Into a pairwise factor, the message is made when the factor needs it, in one scratch
  // vector: the same numbers as a stored one (nothing it is made of changes in between), and half
  // the memory, which at 24,000 states is 5% of a sum-product tree in first-touch page faults.
  const std::size_t ne = g.num_edges();
  std::vector<std::vector<double>> v2f(ne), f2v(ne);
  auto factor_of = [&](std::size_t e) -> const detail::BPFactor& {
    return g.factors[std::size_t(g.edge_factor[e])];
  };
  auto into_pair = [&](std::size_t e) { return factor_of(e).pair != nullptr; };
  for (std::size_t e = 0; e < ne; ++e) {
    const auto c = std::size_t(g.cards[std::size_t(g.edge_var[e])]);
    if (!into_pair(e)) v2f[e].assign(c, 0.0);
    f2v[e].assign(c, 0.0);
  }
  std::vector<double> incoming;
  // The message along edge e into its pairwise factor, into `incoming`; returns its shift.
  auto make_incoming = [&](int e) {
    incoming.resize(std::size_t(g.cards[std::size_t(g.edge_var[std::size_t(e)])]));
    detail::variable_sum(g, g.edge_var[std::size_t(e)], f2v, e, incoming);
    return detail::normalise_log(incoming, semiring);
  };
  // The other edge of edge e's pairwise factor.
  auto other_edge = [&](int e) {
    return factor_of(std::size_t(e)).edges[std::size_t(1 - g.edge_pos[std::size_t(e)])];
  };
  detail::KernelCounts kernels;
  // Under Sum with an absolute tolerance, a pairwise potential's message to a variable is
  // weighted by what the variable multiplies it by, as far as it is known: its unary and its
  // other messages so far (0 until computed). The distribute pass thus weights by the rest of
  // the belief. (Tables take no options: their messages are exact.)
  std::vector<double> weights;
  auto weighted = [&](int e) {
    MessageOptions o = options.messages;
    if (semiring != Semiring::Sum || !(o.sum_absolute_tolerance > 0.0) ||
        !into_pair(std::size_t(e)))
      return o;
    const int v = g.edge_var[std::size_t(e)];
    weights.resize(std::size_t(g.cards[std::size_t(v)]));
    detail::variable_sum(g, v, f2v, e, weights);
    o.target_weights = weights;
    return o;
  };
  std::vector<double> component_log_shift(component_start.size(), 0.0);
  std::size_t comp = component_start.size();

  // Collect: leaves to roots. The shifts taken out by normalising add up to log Z.
  for (std::size_t i = order.size(); i-- > 0;) {
    while (comp > 0 && i < component_start[comp - 1]) --comp;
    const Node& n = order[i];
    if (n.parent_edge < 0) continue;
    const auto pe = std::size_t(n.parent_edge);
    double shift = 0.0;
    if (n.var >= 0) {
      if (into_pair(pe)) continue;  // made where its factor needs it
      detail::variable_sum(g, n.var, f2v, n.parent_edge, v2f[pe]);
      shift = detail::normalise_log(v2f[pe], semiring);
    } else {
      const MessageOptions o = weighted(n.parent_edge);
      if (into_pair(pe)) {
        shift = make_incoming(other_edge(n.parent_edge));
        if (shift == kNegInf) detail::throw_zero_probability(evidence);
        detail::pair_to_variable(g, n.parent_edge, incoming, semiring, o, f2v[pe], kernels);
      } else {
        detail::factor_to_variable(g, n.parent_edge, v2f, semiring, o, f2v[pe], kernels);
      }
      shift += detail::normalise_log(f2v[pe], semiring);
    }
    if (shift == kNegInf) detail::throw_zero_probability(evidence);
    component_log_shift[comp - 1] += shift;
  }
  // Distribute: roots to leaves (not needed for the MAP alone: back-tracking reads only the
  // collect pass's messages into each factor from below).
  for (const Node& n : options.map_only ? std::span<const Node>() : std::span<const Node>(order)) {
    if (n.var >= 0) {
      for (int e : g.var_edges[std::size_t(n.var)]) {
        if (e == n.parent_edge || into_pair(std::size_t(e))) continue;
        detail::variable_sum(g, n.var, f2v, e, v2f[std::size_t(e)]);
        detail::normalise_log(v2f[std::size_t(e)], semiring);
      }
    } else if (into_pair(std::size_t(n.parent_edge))) {
      const int e = other_edge(n.parent_edge);
      make_incoming(n.parent_edge);
      detail::pair_to_variable(g, e, incoming, semiring, weighted(e), f2v[std::size_t(e)], kernels);
      detail::normalise_log(f2v[std::size_t(e)], semiring);
    } else {
      for (int e : g.factors[std::size_t(n.factor)].edges) {
        if (e == n.parent_edge) continue;
        detail::factor_to_variable(g, e, v2f, semiring, weighted(e), f2v[std::size_t(e)], kernels);
        detail::normalise_log(f2v[std::size_t(e)], semiring);
      }
    }
  }

  InferenceResult r;
  r.semiring = semiring;
  r.algorithm = "tree_bp";
  r.exact = true;
  r.kernels = kernels.named();
  r.pruned_states = pruned;
  // Beliefs: every variable's after both passes, only the roots' under map_only (all their
  // messages come from the collect pass), each made in one scratch vector; a root's total (its
  // part of log Z) and best state (where back-tracking starts) are kept.
  std::vector<char> is_root(nv, 0);
  for (std::size_t start : component_start) is_root[std::size_t(order[start].var)] = 1;
  std::vector<double> root_top(nv, kNegInf), log_b;
  std::vector<int> root_best(nv, 0);
  if (!options.map_only) r.beliefs.resize(nv);
  for (std::size_t v = 0; v < nv; ++v) {
    if (options.map_only && !is_root[v]) continue;
    log_b.resize(std::size_t(g.cards[v]));
    detail::variable_sum(g, int(v), f2v, -1, log_b);
    if (!options.map_only) r.beliefs[v] = detail::normalised_exp(log_b);
    if (!is_root[v]) continue;
    root_top[v] = semiring == Semiring::Max ? detail::max_of(log_b) : detail::log_sum_exp(log_b);
    root_best[v] = int(std::max_element(log_b.begin(), log_b.end()) - log_b.begin());
  }
  r.log_z = g.log_constant;
  for (std::size_t c = 0; c < component_start.size(); ++c) {
    const double top = root_top[std::size_t(order[component_start[c]].var)];
    if (top == kNegInf) detail::throw_zero_probability(evidence);
    r.log_z += component_log_shift[c] + top;
  }

  if (semiring == Semiring::Max) {
    // Back-track from each root: every choice maximises given its parent, so ties stay consistent.
    r.map.assign(nv, 0);
    for (const Node& n : order) {
      if (n.var >= 0 && n.parent_edge < 0) {
        r.map[std::size_t(n.var)] = root_best[std::size_t(n.var)];
      } else if (n.factor >= 0) {
        const int pv = g.edge_var[std::size_t(n.parent_edge)];
        const int pos = g.edge_pos[std::size_t(n.parent_edge)];
        if (into_pair(std::size_t(n.parent_edge))) {
          make_incoming(other_edge(n.parent_edge));  // as the collect pass made it
          detail::best_pair_completion(g, n.factor, pos, r.map[std::size_t(pv)], incoming, r.map);
        } else {
          detail::best_completion(g, n.factor, pos, r.map[std::size_t(pv)], v2f, r.map);
        }
      }
    }
  }
  return r;
}

}  // namespace

InferenceResult tree_bp(const PairwiseMRF& mrf, const Evidence& evidence, Semiring semiring,
                        const TreeBPOptions& options) {
  return run_tree_bp(detail::make_bp_graph(mrf, evidence), evidence, semiring, options);
}

InferenceResult tree_bp(const FactorGraph& graph, const Evidence& evidence, Semiring semiring,
                        const TreeBPOptions& options) {
  return run_tree_bp(detail::make_bp_graph(graph, evidence), evidence, semiring, options);
}

bool is_forest(const FactorGraph& graph) {
  return detail::is_forest(detail::make_bp_graph(graph, {}));
}
bool is_forest(const PairwiseMRF& mrf) {
  return detail::is_forest(detail::make_bp_graph(mrf, {}));
}

}  // namespace pgm
