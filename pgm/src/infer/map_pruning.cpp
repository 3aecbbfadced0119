#include "map_pruning.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "../log_math.hpp"

namespace pgm::detail {

namespace {

// The largest log value a factor can take: +inf when unknown.
double factor_max(const BPFactor& f) {
  return f.pair ? f.pair->max_log_psi() : f.table->log_max();
}

double factor_value(const BPGraph& g, const BPFactor& f, const std::vector<int>& x) {
  (void)g;
  if (f.pair) return f.pair->log_psi(x[std::size_t(f.vars[0])], x[std::size_t(f.vars[1])]);
  return f.table->log_value_at(x);
}

int argmax(std::span<const double> v) {
  return int(std::max_element(v.begin(), v.end()) - v.begin());
}

// A feasible assignment by one greedy pass down each tree: a root at the best state of its
// unary; below a pairwise factor, the child's state that is best given its parent's; below a
// larger table, each child at the best state of its unary.
std::vector<int> greedy_assignment(const BPGraph& g, std::span<const TreeNode> order) {
  std::vector<int> x(g.cards.size(), 0);
  for (const TreeNode& n : order) {
    if (n.var >= 0) {
      if (n.parent_edge < 0) x[std::size_t(n.var)] = argmax(g.unary[std::size_t(n.var)]);
      continue;
    }
    const BPFactor& f = g.factors[std::size_t(n.factor)];
    const int parent_pos = g.edge_pos[std::size_t(n.parent_edge)];
    for (std::size_t k = 0; k < f.vars.size(); ++k) {
      if (int(k) == parent_pos) continue;
      const auto v = std::size_t(f.vars[k]);
      const auto& u = g.unary[v];
      if (!f.pair) {
        x[v] = argmax(u);
        continue;
      }
      const int p = x[std::size_t(f.vars[std::size_t(parent_pos)])];
      double best = kNegInf;
      int arg = argmax(u);
      for (int s = 0; s < int(u.size()); ++s) {
        if (u[std::size_t(s)] == kNegInf) continue;
        const double score =
            u[std::size_t(s)] + (k == 1 ? f.pair->log_psi(p, s) : f.pair->log_psi(s, p));
        if (score > best) best = score, arg = s;
      }
      x[v] = arg;
    }
  }
  return x;
}

}  // namespace

std::size_t prune_for_map(BPGraph& g, std::span<const TreeNode> order) {
  // The best conceivable score of the whole model, and a scale for rounding.
  double top = g.log_constant, scale = std::abs(g.log_constant);
  std::vector<double> max_unary(g.cards.size());
  for (std::size_t v = 0; v < g.cards.size(); ++v) {
    max_unary[v] = max_of(g.unary[v]);
    top += max_unary[v];
    scale += std::abs(max_unary[v]);
  }
  for (const BPFactor& f : g.factors) {
    const double m = factor_max(f);
    top += m;
    scale += std::abs(m);
  }
  if (!std::isfinite(top)) return 0;  // a factor's max unknown, or no state left somewhere

  const std::vector<int> x = greedy_assignment(g, order);
  double lower = g.log_constant;
  for (std::size_t v = 0; v < g.cards.size(); ++v) lower += g.unary[v][std::size_t(x[v])];
  for (const BPFactor& f : g.factors) lower += factor_value(g, f, x);
  if (!std::isfinite(lower)) return 0;
  scale += std::abs(lower);
  // Each sum above rounds by a few ulp of `scale`: the margin keeps the proof valid.
  const double margin = 1e-9 * scale;

  std::size_t dropped = 0;
  for (std::size_t v = 0; v < g.cards.size(); ++v) {
    // State s is in no MAP when top - max_unary[v] + unary[s] < lower.
    const double need = lower - (top - max_unary[v]) - margin;
    for (double& u : g.unary[v])
      if (u != kNegInf && u < need) {
        u = kNegInf;
        ++dropped;
      }
  }
  return dropped;
}

}  // namespace pgm::detail
