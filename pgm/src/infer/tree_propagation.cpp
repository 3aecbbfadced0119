#include "tree_propagation.hpp"

#include <algorithm>
#include <iterator>
#include <limits>

#include "table_ops.hpp"

namespace pgm::detail {

namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();
// Below this many entries a table is cheap to pass over: no buckets, no intermediate marginals.
constexpr std::size_t kSmallTable = 4096;
// Buckets and intermediate marginals hold at most this share of the table they serve.
constexpr std::size_t kShare = 16;

std::vector<std::size_t> extents_of(const CliqueTree& t, std::span<const int> ranks) {
  std::vector<std::size_t> e;
  e.reserve(ranks.size());
  for (int r : ranks) e.push_back(std::size_t(t.card[std::size_t(r)]));
  return e;
}

std::size_t states_of(const CliqueTree& t, std::span<const int> ranks) {
  std::size_t n = 1;
  for (int r : ranks) n *= std::size_t(t.card[std::size_t(r)]);
  return n;
}

// Stride, in a row-major table over `sub` (ascending ranks, a subset of `vars`), along each of
// `vars` (0 where absent).
std::vector<std::size_t> strides_in(const CliqueTree& t, std::span<const int> vars,
                                    std::span<const int> sub) {
  const auto sub_strides = row_major_strides(extents_of(t, sub));
  std::vector<std::size_t> s(vars.size(), 0);
  std::size_t j = 0;
  for (std::size_t d = 0; d < vars.size() && j < sub.size(); ++d)
    if (vars[d] == sub[j]) s[d] = sub_strides[j++];
  return s;
}

std::vector<int> union_of(std::span<const int> a, std::span<const int> b) {
  std::vector<int> u;
  std::set_union(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(u));
  return u;
}

// Groups of items whose variables together stay within `limit` table entries, first fit.
struct Group {
  std::vector<int> vars;
  std::vector<std::size_t> members;
};
std::vector<Group> first_fit(const CliqueTree& t, std::size_t count,
                             const std::vector<std::span<const int>>& vars, std::size_t limit) {
  std::vector<Group> groups;
  for (std::size_t i = 0; i < count; ++i) {
    bool placed = false;
    for (Group& g : groups) {
      auto joined = union_of(g.vars, vars[i]);
      if (states_of(t, joined) > limit) continue;
      g.vars = std::move(joined);
      g.members.push_back(i);
      placed = true;
      break;
    }
    if (!placed) groups.push_back({std::vector<int>(vars[i].begin(), vars[i].end()), {i}});
  }
  return groups;
}

// table (over `vars`) += each addend. Each direct addition is a pass over the table, so a big
// table gets small addends through buckets (built the same way, recursively).
void add_all(const CliqueTree& t, std::span<double> table, std::span<const int> vars,
             std::span<const RankedTable> addends) {
  const auto extent = extents_of(t, vars);
  auto add_direct = [&](const RankedTable& a) {
    std::vector<std::size_t> stride(vars.size(), 0);
    for (std::size_t j = 0; j < a.vars.size(); ++j) {
      const auto d =
          std::size_t(std::lower_bound(vars.begin(), vars.end(), a.vars[j]) - vars.begin());
      stride[d] = a.stride[j];
    }
    add_broadcast(table, extent, stride, a.values);
  };
  if (table.size() < kSmallTable || addends.size() <= 2) {
    for (const RankedTable& a : addends) add_direct(a);
    return;
  }
  std::vector<std::span<const int>> scopes;
  for (const RankedTable& a : addends) scopes.emplace_back(a.vars);
  Table bucket;
  std::vector<RankedTable> members;
  for (const Group& g : first_fit(t, addends.size(), scopes, table.size() / kShare)) {
    if (g.members.size() == 1) {
      add_direct(addends[g.members[0]]);
      continue;
    }
    members.clear();
    for (std::size_t i : g.members) members.push_back(addends[i]);
    bucket.assign(states_of(t, g.vars), 0.0);
    add_all(t, bucket, g.vars, members);
    add_direct({g.vars, row_major_strides(extents_of(t, g.vars)), bucket});
  }
}

// outs[i] = the marginal of `table` (over `vars`) on targets[i]. Each direct marginal is a pass
// over the table, so small targets are taken from intermediate marginals over groups of them.
void marginalise_all(const CliqueTree& t, std::span<const double> table, std::span<const int> vars,
                     const std::vector<std::span<const int>>& targets,
                     const std::vector<std::span<double>>& outs, Semiring semiring) {
  const auto extent = extents_of(t, vars);
  auto direct = [&](std::size_t i) {
    marginalise(table, extent, strides_in(t, vars, targets[i]), semiring, outs[i]);
  };
  if (table.size() < kSmallTable || targets.size() <= 2) {
    for (std::size_t i = 0; i < targets.size(); ++i) direct(i);
    return;
  }
  for (const Group& g : first_fit(t, targets.size(), targets, table.size() / kShare)) {
    if (g.members.size() == 1) {
      direct(g.members[0]);
      continue;
    }
    Table middle(states_of(t, g.vars));
    marginalise(table, extent, strides_in(t, vars, g.vars), semiring, middle);
    std::vector<std::span<const int>> sub_targets;
    std::vector<std::span<double>> sub_outs;
    for (std::size_t i : g.members) {
      sub_targets.push_back(targets[i]);
      sub_outs.push_back(outs[i]);
    }
    marginalise_all(t, middle, g.vars, sub_targets, sub_outs, semiring);
  }
}

}  // namespace

TreePropagation::TreePropagation(const CliqueTree& tree, Semiring semiring,
                                 std::span<const RankedTable> factors)
    : t_(tree),
      semiring_(semiring),
      homed_(tree.cliques.size()),
      homed_index_(tree.cliques.size()),
      num_factors_(factors.size()),
      separator_states_(tree.cliques.size()),
      up_(tree.cliques.size()) {
  for (std::size_t c = 0; c < tree.cliques.size(); ++c)
    separator_states_[c] = states_of(tree, separator_vars(c));
  for (std::size_t i = 0; i < factors.size(); ++i) {
    const auto c = std::size_t(t_.home[std::size_t(factors[i].vars.front())]);
    homed_[c].push_back(factors[i]);
    homed_index_[c].push_back(i);
  }
}

std::span<const int> TreePropagation::separator_vars(std::size_t c) const {
  const auto& cl = t_.cliques[c];
  return {cl.vars.data() + cl.vars.size() - cl.separator, cl.separator};
}

void TreePropagation::build(std::size_t c) {
  const auto& cl = t_.cliques[c];
  std::vector<RankedTable> parts = homed_[c];
  for (int ch : cl.children) {
    const auto sep = separator_vars(std::size_t(ch));
    parts.push_back({std::vector<int>(sep.begin(), sep.end()),
                     row_major_strides(extents_of(t_, sep)), up_[std::size_t(ch)]});
  }
  buffer_.assign(cl.states, 0.0);
  add_all(t_, buffer_, cl.vars, parts);
}

double TreePropagation::collect() {
  double total = 0.0;
  for (std::size_t c = 0; c < t_.cliques.size(); ++c) {
    build(c);
    const auto& cl = t_.cliques[c];
    const auto extent = extents_of(t_, cl.vars);
    const auto to_separator = strides_in(t_, cl.vars, separator_vars(c));
    if (cl.parent < 0) {
      double root = 0.0;
      marginalise(buffer_, extent, to_separator, semiring_, std::span<double>(&root, 1));
      total += root;
      continue;
    }
    up_[c].resize(separator_states_[c]);
    marginalise(buffer_, extent, to_separator, semiring_, up_[c]);
  }
  return total;
}

TreePropagation::Marginals TreePropagation::distribute(bool factor_beliefs) {
  const std::size_t n = t_.vertex.size(), cliques = t_.cliques.size();
  Marginals out;
  out.log_beliefs.resize(n);
  if (factor_beliefs) out.factor_log_beliefs.resize(num_factors_);
  if (semiring_ == Semiring::Max) out.map.assign(n, 0);

  // The smallest table holding each variable: its clique, or the separator with the parent.
  std::vector<std::vector<int>> from_clique(cliques), from_separator(cliques);
  {
    std::vector<std::size_t> best_states(n, std::numeric_limits<std::size_t>::max());
    std::vector<std::pair<std::size_t, bool>> best(n);
    for (std::size_t c = 0; c < cliques; ++c) {
      const auto& cl = t_.cliques[c];
      for (std::size_t d = 0; d < cl.vars.size(); ++d) {
        const auto r = std::size_t(cl.vars[d]);
        const bool in_separator = d >= cl.vars.size() - cl.separator;
        const std::size_t states = in_separator ? separator_states_[c] : cl.states;
        if (states < best_states[r]) {
          best_states[r] = states;
          best[r] = {c, in_separator};
        }
      }
    }
    for (std::size_t r = 0; r < n; ++r)
      (best[r].second ? from_separator : from_clique)[best[r].first].push_back(int(r));
  }
  // Reads the marginals of `readers` (ranks among `vars`) off a calibrated table.
  auto read = [&](std::span<const double> table, std::span<const int> vars,
                  const std::vector<int>& readers) {
    if (readers.empty()) return;
    auto all = dimension_marginals(table, extents_of(t_, vars), semiring_);
    for (int r : readers) {
      const auto d = std::size_t(std::find(vars.begin(), vars.end(), r) - vars.begin());
      out.log_beliefs[std::size_t(r)] = std::move(all[d]);
    }
  };

  // Messages from parents, made when the parent is done and used once; their tables are
  // recycled (fresh memory costs page faults).
  std::vector<Table> down(cliques), spare;
  auto take = [&](std::size_t size) {
    Table t;
    if (!spare.empty()) {
      t = std::move(spare.back());
      spare.pop_back();
    }
    t.resize(size);
    return t;
  };
  std::vector<std::size_t> stack;
  for (std::size_t c = cliques; c-- > 0;)
    if (t_.cliques[c].parent < 0) stack.push_back(c);
  Table separator_belief;
  while (!stack.empty()) {
    const std::size_t c = stack.back();
    stack.pop_back();
    const auto& cl = t_.cliques[c];
    const auto extent = extents_of(t_, cl.vars);
    const auto sep = separator_vars(c);
    build(c);
    if (semiring_ == Semiring::Max) {
      // The best entry given the parent's choice, in the table as the collect pass saw it. The
      // variables eliminated here lead the layout: together they step by the separator size.
      const std::size_t free = cl.vars.size() - cl.separator;
      const auto stride = row_major_strides(extent);
      std::size_t offset = 0;
      for (std::size_t d = free; d < cl.vars.size(); ++d)
        offset += std::size_t(out.map[std::size_t(cl.vars[d])]) * stride[d];
      std::size_t combos = 1;
      for (std::size_t d = 0; d < free; ++d) combos *= extent[d];
      const std::size_t e_extent[] = {combos};
      const std::size_t e_stride[] = {separator_states_[c]};
      std::size_t best = restricted_argmax(buffer_, offset, e_extent, e_stride);
      for (std::size_t d = free; d-- > 0;) {
        out.map[std::size_t(cl.vars[d])] = int(best % extent[d]);
        best /= extent[d];
      }
    }
    if (cl.parent >= 0) {
      add_broadcast(buffer_, extent, strides_in(t_, cl.vars, sep), down[c]);
      if (!from_separator[c].empty()) {
        separator_belief.resize(up_[c].size());
        for (std::size_t k = 0; k < up_[c].size(); ++k)
          separator_belief[k] = up_[c][k] + down[c][k];
        read(separator_belief, sep, from_separator[c]);
      }
      spare.push_back(std::move(down[c]));
      down[c] = Table();
    }
    read(buffer_, cl.vars, from_clique[c]);
    // A factor's marginal, in its own layout: each of its variables steps by its own stride.
    if (factor_beliefs)
      for (std::size_t k = 0; k < homed_[c].size(); ++k) {
        const RankedTable& f = homed_[c][k];
        std::vector<std::size_t> stride(cl.vars.size(), 0);
        std::size_t size = 1;
        for (std::size_t j = 0; j < f.vars.size(); ++j) {
          const auto d = std::size_t(std::lower_bound(cl.vars.begin(), cl.vars.end(), f.vars[j]) -
                                     cl.vars.begin());
          stride[d] = f.stride[j];
          size += f.stride[j] * std::size_t(t_.card[std::size_t(f.vars[j])] - 1);
        }
        auto& belief = out.factor_log_beliefs[homed_index_[c][k]];
        belief.resize(size);
        marginalise(buffer_, extent, stride, semiring_, belief);
      }
    if (cl.children.empty()) continue;
    std::vector<std::span<const int>> targets;
    std::vector<std::span<double>> outs;
    for (int ch : cl.children) {
      down[std::size_t(ch)] = take(separator_states_[std::size_t(ch)]);
      targets.push_back(separator_vars(std::size_t(ch)));
      outs.emplace_back(down[std::size_t(ch)]);
    }
    marginalise_all(t_, buffer_, cl.vars, targets, outs, semiring_);
    for (int ch : cl.children) {
      auto& d = down[std::size_t(ch)];
      const auto& u = up_[std::size_t(ch)];
      // The marginal divided by the child's own message, with 0/0 = 0.
      for (std::size_t k = 0; k < d.size(); ++k) d[k] = u[k] == kNegInf ? kNegInf : d[k] - u[k];
    }
    for (std::size_t i = cl.children.size(); i-- > 0;) stack.push_back(std::size_t(cl.children[i]));
  }
  return out;
}

}  // namespace pgm::detail
