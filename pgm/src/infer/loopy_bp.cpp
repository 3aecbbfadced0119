#include "pgm/infer/loopy_bp.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <string>

#include "../log_math.hpp"
#include "bp_graph.hpp"
#include "pgm/error.hpp"
#include "result_util.hpp"

namespace pgm {

const char* to_string(LoopySchedule schedule) {
  switch (schedule) {
    case LoopySchedule::Flooding:
      return "flooding";
    case LoopySchedule::Residual:
      return "residual";
  }
  return "unknown";
}

LoopySchedule loopy_schedule_from_string(const std::string& name) {
  for (auto s : {LoopySchedule::Flooding, LoopySchedule::Residual})
    if (name == to_string(s)) return s;
  throw Error("unknown schedule '" + name + "' (expected flooding or residual)");
}

using detail::BPGraph;
using detail::kNegInf;

namespace {

// Largest change between two normalised log messages, measured on probabilities (max-norm).
double distance(std::span<const double> a, std::span<const double> b) {
  double d = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k)
    d = std::max(d, std::abs(std::exp(a[k]) - std::exp(b[k])));
  return d;
}

// Geometric damping in log space; -inf stays -inf.
void damp(std::span<double> fresh, std::span<const double> old, double damping, Semiring semiring) {
  if (damping <= 0.0) return;
  for (std::size_t k = 0; k < fresh.size(); ++k)
    fresh[k] = (fresh[k] == kNegInf || old[k] == kNegInf)
                   ? kNegInf
                   : (1.0 - damping) * fresh[k] + damping * old[k];
  detail::normalise_log(fresh, semiring);
}

class LoopyBP {
 public:
  LoopyBP(const BPGraph& g, const Evidence& evidence, Semiring semiring, const LoopyBPOptions& o)
      : g_(g),
        evidence_(evidence),
        semiring_(semiring),
        o_(o),
        v2f_(g.num_edges()),
        f2v_(g.num_edges()),
        next_(g.num_edges()) {
    if (!(o.damping >= 0.0 && o.damping < 1.0))
      throw Error("loopy BP damping must be in [0, 1), got " + std::to_string(o.damping));
    if (!(o.tolerance > 0.0)) throw Error("loopy BP tolerance must be positive");
    for (std::size_t e = 0; e < g.num_edges(); ++e) {
      const auto c = std::size_t(g.cards[std::size_t(g.edge_var[e])]);
      f2v_[e].assign(c, -std::log(double(c)));  // uniform
      v2f_[e].assign(c, 0.0);
      next_[e].assign(c, 0.0);
    }
  }

  InferenceResult run() {
    for (std::size_t v = 0; v < g_.cards.size(); ++v) update_variable(int(v));
    if (o_.schedule == LoopySchedule::Flooding)
      flood();
    else
      residual();
    return finish();
  }

 private:
  void update_variable(int v) {
    for (int e : g_.var_edges[std::size_t(v)]) {
      detail::variable_sum(g_, v, f2v_, e, v2f_[std::size_t(e)]);
      if (detail::normalise_log(v2f_[std::size_t(e)], semiring_) == kNegInf)
        detail::throw_zero_probability(evidence_);
    }
  }

  // Candidate factor-to-variable message for edge e into next_[e]; returns its change.
  double propose(int e) {
    auto& m = next_[std::size_t(e)];
    detail::factor_to_variable(g_, e, v2f_, semiring_, o_.messages, m, kernels_);
    if (detail::normalise_log(m, semiring_) == kNegInf) detail::throw_zero_probability(evidence_);
    damp(m, f2v_[std::size_t(e)], o_.damping, semiring_);
    return distance(m, f2v_[std::size_t(e)]);
  }

  void flood() {
    const std::size_t ne = g_.num_edges();
    std::vector<double> d(ne, 0.0);
    std::vector<detail::KernelCounts> counts(ne);
    for (iterations_ = 0; iterations_ < o_.max_iterations;) {
      double change = 0.0;
      // Every new message from the previous iteration's messages: independent, so parallel.
#pragma omp parallel for schedule(dynamic, 1) if (ne > 64)
      for (std::size_t e = 0; e < ne; ++e) {
        auto& m = next_[e];
        detail::factor_to_variable(g_, int(e), v2f_, semiring_, o_.messages, m, counts[e]);
        d[e] = detail::normalise_log(m, semiring_);
      }
      for (std::size_t e = 0; e < ne; ++e) {
        if (d[e] == kNegInf) detail::throw_zero_probability(evidence_);
        kernels_.add(counts[e]);
        counts[e] = {};
        damp(next_[e], f2v_[e], o_.damping, semiring_);
        change = std::max(change, distance(next_[e], f2v_[e]));
        std::swap(f2v_[e], next_[e]);
      }
      for (std::size_t v = 0; v < g_.cards.size(); ++v) update_variable(int(v));
      ++iterations_;
      residual_ = change;
      if (change < o_.tolerance) {
        converged_ = true;
        break;
      }
    }
  }

  // Residual BP: always commit the pending message that changes most (lazy max-heap).
  void residual() {
    const std::size_t ne = g_.num_edges();
    std::vector<double> res(ne, 0.0);
    std::vector<unsigned> version(ne, 0);
    std::priority_queue<std::tuple<double, int, unsigned>> heap;
    for (std::size_t e = 0; e < ne; ++e) {
      res[e] = propose(int(e));
      heap.emplace(res[e], int(e), 0u);
    }
    const std::size_t max_updates = o_.max_iterations * std::max<std::size_t>(ne, 1);
    std::size_t updates = 0;
    residual_ = 0.0;
    while (!heap.empty()) {
      auto [r, e, ver] = heap.top();
      if (ver != version[std::size_t(e)]) {
        heap.pop();
        continue;
      }
      residual_ = r;
      if (r < o_.tolerance) {
        converged_ = true;
        break;
      }
      if (updates >= max_updates) break;
      heap.pop();
      ++updates;
      std::swap(f2v_[std::size_t(e)], next_[std::size_t(e)]);
      res[std::size_t(e)] = 0.0;
      ++version[std::size_t(e)];
      heap.emplace(0.0, e, version[std::size_t(e)]);
      // The variable's other outgoing messages change, and with them the candidates of its
      // other factors' messages to their other variables.
      const int v = g_.edge_var[std::size_t(e)];
      for (int ev : g_.var_edges[std::size_t(v)]) {
        if (ev == e) continue;
        detail::variable_sum(g_, v, f2v_, ev, v2f_[std::size_t(ev)]);
        if (detail::normalise_log(v2f_[std::size_t(ev)], semiring_) == kNegInf)
          detail::throw_zero_probability(evidence_);
        for (int e2 : g_.factors[std::size_t(g_.edge_factor[std::size_t(ev)])].edges) {
          if (e2 == ev) continue;
          res[std::size_t(e2)] = propose(e2);
          heap.emplace(res[std::size_t(e2)], e2, ++version[std::size_t(e2)]);
        }
      }
    }
    iterations_ = ne ? (updates + ne - 1) / ne : 0;
    if (ne == 0) converged_ = true;
  }

  InferenceResult finish() {
    InferenceResult r;
    r.semiring = semiring_;
    r.algorithm = "loopy_bp";
    r.exact = false;
    r.converged = converged_;
    r.iterations = iterations_;
    r.residual = residual_;
    r.kernels = kernels_.named();
    const std::size_t nv = g_.cards.size();
    std::vector<std::vector<double>> log_b(nv);
    r.beliefs.resize(nv);
    for (std::size_t v = 0; v < nv; ++v) {
      log_b[v].resize(std::size_t(g_.cards[v]));
      detail::variable_sum(g_, int(v), f2v_, -1, log_b[v]);
      if (detail::max_of(log_b[v]) == kNegInf) detail::throw_zero_probability(evidence_);
      r.beliefs[v] = detail::normalised_exp(log_b[v]);
    }
    if (semiring_ == Semiring::Max) {
      r.map.resize(nv);
      for (std::size_t v = 0; v < nv; ++v)
        r.map[v] = int(std::max_element(log_b[v].begin(), log_b[v].end()) - log_b[v].begin());
      r.log_z = detail::log_score(g_, r.map);
    } else {
      r.log_z = bethe_log_z(log_b);
    }
    return r;
  }

  // The Bethe approximation of log Z at the current messages:
  // sum_f [E_bf log f + H(bf)] + sum_v [E_bv log u_v + (1 - d_v) H(bv)].
  // With the factor belief bf(x) = f(x) prod_k m_k(x_k) / Z_f, a factor's term is
  // log Z_f - sum_k E_bf[log m_k]: it needs only bf's marginals, which are each incoming message
  // plus the factor's outgoing message. So no factor is ever expanded into a table, and a
  // computed pairwise potential at 24,000 states costs two messages through its own kernels.
  double bethe_log_z(const std::vector<std::vector<double>>& log_b) const {
    double total = g_.log_constant;
    for (std::size_t v = 0; v < log_b.size(); ++v) {
      const double z = detail::log_sum_exp(log_b[v]);
      const double d = double(g_.var_edges[v].size());
      for (std::size_t k = 0; k < log_b[v].size(); ++k) {
        const double lp = log_b[v][k] - z;
        if (lp == kNegInf) continue;
        total += std::exp(lp) * (g_.unary[v][k] - (1.0 - d) * lp);
      }
    }
    // Factors are independent: their terms in parallel, summed in order (the same total
    // whatever the thread count).
    const std::size_t nf = g_.factors.size();
    std::vector<double> term(nf, 0.0);
#pragma omp parallel for schedule(dynamic, 1) if (nf > 16)
    for (std::size_t f = 0; f < nf; ++f) term[f] = factor_bethe_term(g_.factors[f]);
    for (double t : term) {
      if (std::isnan(t) || t == kNegInf) detail::throw_zero_probability(evidence_);
      total += t;
    }
    return total;
  }

  // log Z_f - sum_k E_bf[log m_k] for one factor (see bethe_log_z).
  double factor_bethe_term(const detail::BPFactor& bf) const {
    double term = 0.0;
    std::vector<double> belief;
    detail::KernelCounts unused;
    for (std::size_t k = 0; k < bf.edges.size(); ++k) {
      const auto& in = v2f_[std::size_t(bf.edges[k])];
      belief.resize(in.size());
      detail::factor_to_variable(g_, bf.edges[k], v2f_, Semiring::Sum, o_.messages, belief, unused);
      for (std::size_t x = 0; x < in.size(); ++x) belief[x] += in[x];
      const double z = detail::log_sum_exp(belief);
      if (z == kNegInf) return kNegInf;
      if (k == 0) term = z;  // the same Z_f from every marginal, up to rounding
      for (std::size_t x = 0; x < in.size(); ++x)
        if (belief[x] != kNegInf) term -= std::exp(belief[x] - z) * in[x];
    }
    return term;
  }

  const BPGraph& g_;
  const Evidence& evidence_;
  Semiring semiring_;
  LoopyBPOptions o_;
  std::vector<std::vector<double>> v2f_, f2v_, next_;
  detail::KernelCounts kernels_;
  std::size_t iterations_ = 0;
  double residual_ = 0.0;
  bool converged_ = false;
};

}  // namespace

InferenceResult loopy_bp(const FactorGraph& graph, const Evidence& evidence, Semiring semiring,
                         const LoopyBPOptions& options) {
  const BPGraph g = detail::make_bp_graph(graph, evidence);
  return LoopyBP(g, evidence, semiring, options).run();
}

InferenceResult loopy_bp(const PairwiseMRF& mrf, const Evidence& evidence, Semiring semiring,
                         const LoopyBPOptions& options) {
  const BPGraph g = detail::make_bp_graph(mrf, evidence);
  return LoopyBP(g, evidence, semiring, options).run();
}

}  // namespace pgm
