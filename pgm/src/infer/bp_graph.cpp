#include "bp_graph.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "../log_math.hpp"
#include "pgm/error.hpp"

namespace pgm::detail {

namespace {

void add_edges(BPGraph& g, int f) {
  BPFactor& factor = g.factors[std::size_t(f)];
  for (std::size_t k = 0; k < factor.vars.size(); ++k) {
    const int e = static_cast<int>(g.edge_var.size());
    g.edge_var.push_back(factor.vars[k]);
    g.edge_factor.push_back(f);
    g.edge_pos.push_back(static_cast<int>(k));
    g.var_edges[std::size_t(factor.vars[k])].push_back(e);
    factor.edges.push_back(e);
  }
}

void init_unaries(BPGraph& g, const Evidence& evidence) {
  evidence.validate(g.cards);
  g.unary.resize(g.cards.size());
  g.var_edges.resize(g.cards.size());
  for (std::size_t v = 0; v < g.cards.size(); ++v) {
    if (g.unary[v].empty()) g.unary[v].assign(std::size_t(g.cards[v]), 0.0);
    evidence.apply(int(v), g.unary[v]);
  }
}

}  // namespace

BPGraph make_bp_graph(const FactorGraph& graph, const Evidence& evidence) {
  BPGraph g;
  g.cards = graph.cards();
  g.unary.resize(g.cards.size());
  // Largest scopes first, so each factor finds a container among those already kept.
  std::vector<std::size_t> order(graph.num_factors());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return graph.factor(a).scope().size() > graph.factor(b).scope().size();
  });
  std::vector<TableFactor*> kept;            // merged or original tables, per kept factor
  std::vector<const TableFactor*> original;  // the model's table while unmerged
  std::vector<std::vector<int>> kept_of_var(g.cards.size());
  for (std::size_t f : order) {
    const TableFactor& t = graph.factor(f);
    const VarSet& s = t.scope();
    if (s.empty()) {
      g.log_constant += t[0];
      continue;
    }
    if (s.size() == 1) {
      auto& u = g.unary[std::size_t(s[0].id)];
      if (u.empty()) u.assign(std::size_t(s[0].card), 0.0);
      for (std::size_t k = 0; k < u.size(); ++k) u[k] += t[k];
      continue;
    }
    int container = -1;
    for (int k : kept_of_var[std::size_t(s[0].id)]) {
      const TableFactor& c =
          kept[std::size_t(k)] ? *kept[std::size_t(k)] : *original[std::size_t(k)];
      if (s.is_subset_of(c.scope())) {
        container = k;
        break;
      }
    }
    if (container < 0) {
      const int k = static_cast<int>(original.size());
      original.push_back(&t);
      kept.push_back(nullptr);
      for (const Var& v : s) kept_of_var[std::size_t(v.id)].push_back(k);
      continue;
    }
    auto c = std::size_t(container);
    if (!kept[c]) {
      g.owned.push_back(*original[c]);  // copy on first merge only
      kept[c] = &g.owned.back();
    }
    *kept[c] *= t;
  }
  init_unaries(g, evidence);
  for (std::size_t k = 0; k < original.size(); ++k) {
    BPFactor bf;
    bf.table = kept[k] ? kept[k] : original[k];
    for (const Var& v : bf.table->scope()) bf.vars.push_back(v.id);
    g.factors.push_back(std::move(bf));
    add_edges(g, static_cast<int>(g.factors.size() - 1));
  }
  return g;
}

BPGraph make_bp_graph(const PairwiseMRF& mrf, const Evidence& evidence) {
  BPGraph g;
  g.cards = mrf.cards();
  g.unary.resize(g.cards.size());
  for (std::size_t v = 0; v < g.cards.size(); ++v) {
    auto u = mrf.unary(int(v));
    g.unary[v].assign(u.begin(), u.end());
  }
  init_unaries(g, evidence);
  for (const auto& e : mrf.edges()) {
    BPFactor bf;
    bf.vars = {e.u, e.v};
    bf.pair = e.psi.get();
    g.factors.push_back(std::move(bf));
    add_edges(g, static_cast<int>(g.factors.size() - 1));
  }
  return g;
}

std::map<std::string, std::size_t> KernelCounts::named() const {
  std::map<std::string, std::size_t> out;
  for (std::size_t k = 0; k < n.size(); ++k)
    if (n[k]) out[to_string(static_cast<MessageKernel>(k))] = n[k];
  return out;
}

double factor_log_value(const BPFactor& f, std::span<const int> x) {
  if (f.pair) return f.pair->log_psi(x[std::size_t(f.vars[0])], x[std::size_t(f.vars[1])]);
  return f.table->log_value_at(x);
}

double log_score(const BPGraph& g, std::span<const int> x) {
  double s = g.log_constant;
  for (std::size_t v = 0; v < x.size(); ++v) s += g.unary[v][std::size_t(x[v])];
  for (const BPFactor& f : g.factors) s += factor_log_value(f, x);
  return s;
}

bool is_forest(const BPGraph& g) {
  // Union-find over variables and factors: an edge joining two nodes already connected is a cycle.
  const std::size_t nv = g.cards.size();
  std::vector<std::size_t> parent(nv + g.factors.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (std::size_t e = 0; e < g.num_edges(); ++e) {
    const std::size_t a = find(std::size_t(g.edge_var[e])),
                      b = find(nv + std::size_t(g.edge_factor[e]));
    if (a == b) return false;
    parent[a] = b;
  }
  return true;
}

double normalise_log(std::span<double> m, Semiring semiring) {
  const double shift = semiring == Semiring::Max ? max_of(m) : log_sum_exp(m);
  if (shift == kNegInf) return kNegInf;
  for (double& x : m) x -= shift;
  return shift;
}

void variable_sum(const BPGraph& g, int var, const std::vector<std::vector<double>>& f2v, int skip,
                  std::span<double> out) {
  const auto& u = g.unary[std::size_t(var)];
  std::copy(u.begin(), u.end(), out.begin());
  for (int e : g.var_edges[std::size_t(var)]) {
    if (e == skip) continue;
    const auto& m = f2v[std::size_t(e)];
    for (std::size_t k = 0; k < out.size(); ++k) out[k] += m[k];
  }
}

namespace {

// Walks every joint state of a table factor, calling f(index, states).
template <class F>
void for_each_state(const BPFactor& bf, const std::vector<int>& cards, F f) {
  const std::size_t n = bf.table->size();
  std::vector<int> x(bf.vars.size(), 0);
  for (std::size_t idx = 0; idx < n; ++idx) {
    f(idx, x);
    for (std::size_t k = x.size(); k-- > 0;) {
      if (++x[k] < cards[std::size_t(bf.vars[k])]) break;
      x[k] = 0;
    }
  }
}

}  // namespace

void factor_to_variable(const BPGraph& g, int e, const std::vector<std::vector<double>>& v2f,
                        Semiring semiring, const MessageOptions& options, std::span<double> out,
                        KernelCounts& kernels) {
  const BPFactor& bf = g.factors[std::size_t(g.edge_factor[std::size_t(e)])];
  const int pos = g.edge_pos[std::size_t(e)];
  if (bf.pair) {
    pair_to_variable(g, e, v2f[std::size_t(bf.edges[std::size_t(1 - pos)])], semiring, options, out,
                     kernels);
    return;
  }
  // A table of any arity: out[x_pos] = (+) over the other states of table + incoming messages.
  std::fill(out.begin(), out.end(), kNegInf);
  const TableFactor& t = *bf.table;
  auto score = [&](std::size_t idx, const std::vector<int>& x) {
    double s = t[idx];
    for (std::size_t k = 0; k < x.size(); ++k)
      if (int(k) != pos) s += v2f[std::size_t(bf.edges[k])][std::size_t(x[k])];
    return s;
  };
  for_each_state(bf, g.cards, [&](std::size_t idx, const std::vector<int>& x) {
    double& o = out[std::size_t(x[std::size_t(pos)])];
    o = std::max(o, score(idx, x));
  });
  if (semiring == Semiring::Sum) {
    std::vector<double> sum(out.size(), 0.0);
    for_each_state(bf, g.cards, [&](std::size_t idx, const std::vector<int>& x) {
      const auto s = std::size_t(x[std::size_t(pos)]);
      if (out[s] != kNegInf) sum[s] += std::exp(score(idx, x) - out[s]);
    });
    for (std::size_t s = 0; s < out.size(); ++s)
      if (out[s] != kNegInf) out[s] += std::log(sum[s]);
  }
  kernels.add(MessageKernel::DenseTable);
}

void pair_to_variable(const BPGraph& g, int e, std::span<const double> in, Semiring semiring,
                      const MessageOptions& options, std::span<double> out, KernelCounts& kernels) {
  const BPFactor& bf = g.factors[std::size_t(g.edge_factor[std::size_t(e)])];
  const Direction dir = g.edge_pos[std::size_t(e)] == 1 ? Direction::RowToCol : Direction::ColToRow;
  kernels.add(bf.pair->message(dir, semiring, in, out, options));
}

void best_pair_completion(const BPGraph& g, int f, int fixed_pos, int fixed_state,
                          std::span<const double> in, std::vector<int>& assignment) {
  const BPFactor& bf = g.factors[std::size_t(f)];
  int best = 0;
  double best_score = kNegInf;
  for (int s = 0; s < int(in.size()); ++s) {
    if (in[std::size_t(s)] == kNegInf) continue;
    const double v = in[std::size_t(s)] + (fixed_pos == 0 ? bf.pair->log_psi(fixed_state, s)
                                                          : bf.pair->log_psi(s, fixed_state));
    if (v > best_score) {
      best_score = v;
      best = s;
    }
  }
  assignment[std::size_t(bf.vars[std::size_t(1 - fixed_pos)])] = best;
}

void best_completion(const BPGraph& g, int f, int fixed_pos, int fixed_state,
                     const std::vector<std::vector<double>>& v2f, std::vector<int>& assignment) {
  const BPFactor& bf = g.factors[std::size_t(f)];
  const TableFactor& t = *bf.table;
  double best_score = kNegInf;
  std::vector<int> best;
  for_each_state(bf, g.cards, [&](std::size_t idx, const std::vector<int>& x) {
    if (x[std::size_t(fixed_pos)] != fixed_state) return;
    double s = t[idx];
    for (std::size_t k = 0; k < x.size(); ++k)
      if (int(k) != fixed_pos) s += v2f[std::size_t(bf.edges[k])][std::size_t(x[k])];
    if (best.empty() || s > best_score) {
      best_score = s;
      best = x;
    }
  });
  for (std::size_t k = 0; k < best.size(); ++k)
    if (int(k) != fixed_pos) assignment[std::size_t(bf.vars[k])] = best[k];
}

}  // namespace pgm::detail
