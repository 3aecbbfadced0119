// TRW-S (trws.hpp). Variables are visited in index order, forward then backward. At variable s,
// with theta_s its unary plus every incoming message, the message into each later (forward) or
// earlier (backward) neighbour t through factor f is
//   m_ft(x_t) = max_{x_s} [ theta_f(x_s, x_t) + gamma_s theta_s(x_s) - m_fs(x_s) ],
// gamma_s = 1 / max(earlier neighbours, later neighbours): the weights of the monotonic chains
// the graph is split into. The answer is decoded in the forward pass, each variable given the
// best state against its earlier neighbours' states and its later neighbours' messages.
//
// The bound: theta_s for every variable and theta_f - m_fs - m_ft for every factor sum to the
// model's log score whatever the messages (the messages cancel), so the sum of their maxima
// bounds every assignment's score. Each factor's term is folded into its later variable first
// (max over the earlier one), which makes the bound exact on a tree at BP's fixed point.

#include "pgm/infer/trws.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "../log_math.hpp"
#include "bp_graph.hpp"
#include "pgm/error.hpp"
#include "result_util.hpp"

namespace pgm {
namespace {

using detail::BPFactor;
using detail::BPGraph;
using detail::kNegInf;

class Trws {
 public:
  Trws(const BPGraph& g, const Evidence& evidence, const TrwsOptions& o)
      : g_(g), evidence_(evidence), o_(o), f2v_(g.num_edges()), in_(g.num_edges()) {
    if (!(o.tolerance >= 0.0)) throw Error("TRW-S tolerance must be non-negative");
    if (o.max_iterations == 0) throw Error("TRW-S needs at least one iteration");
    for (std::size_t f = 0; f < g.factors.size(); ++f)
      if (g.factors[f].vars.size() != 2)
        throw ModelError("TRW-S needs a pairwise model: factor " + std::to_string(f) + " is over " +
                         std::to_string(g.factors[f].vars.size()) + " variables");
    for (std::size_t e = 0; e < g.num_edges(); ++e) {
      const auto c = std::size_t(g.cards[std::size_t(g.edge_var[e])]);
      f2v_[e].assign(c, 0.0);
      in_[e].assign(c, 0.0);
    }
    gamma_.resize(g.cards.size());
    for (std::size_t s = 0; s < g.cards.size(); ++s) {
      int before = 0, after = 0;
      for (int e : g.var_edges[s]) (other_var(e) < int(s) ? before : after)++;
      gamma_[s] = 1.0 / std::max(1, std::max(before, after));
    }
    x_.assign(g.cards.size(), 0);
  }

  InferenceResult run() {
    InferenceResult r;
    r.semiring = Semiring::Max;
    r.algorithm = "trws";
    r.exact = false;
    r.converged = false;
    double best_score = kNegInf, bound = std::numeric_limits<double>::infinity();
    std::vector<int> best;
    for (r.iterations = 0; r.iterations < o_.max_iterations;) {
      pass(true);
      pass(false);
      ++r.iterations;
      if (const double s = detail::log_score(g_, x_); s > best_score) best_score = s, best = x_;
      const double b = current_bound(), before = bound;
      bound = std::min(bound, b);
      const double scale = std::max(1.0, std::abs(bound));
      r.residual = bound - best_score;
      if (bound - best_score <= o_.tolerance * scale) {
        r.exact = r.converged = true;
        break;
      }
      if (std::isfinite(before) && before - bound <= o_.tolerance * scale) {
        r.converged = true;
        break;
      }
    }
    if (best_score == kNegInf)  // every decoded assignment hit a zero of the model
      throw ModelError("TRW-S found no assignment of positive probability in " +
                       std::to_string(r.iterations) + " iterations");
    r.map = best;
    r.log_z = best_score;
    r.bound = bound;
    r.kernels = kernels_.named();
    r.beliefs.resize(g_.cards.size());
    std::vector<double> theta;
    for (std::size_t s = 0; s < g_.cards.size(); ++s) {
      node_potential(int(s), theta);
      r.beliefs[s] = detail::normalised_exp(theta);
    }
    return r;
  }

 private:
  int other_edge(int e) const {
    const BPFactor& f = g_.factors[std::size_t(g_.edge_factor[std::size_t(e)])];
    return f.edges[std::size_t(1 - g_.edge_pos[std::size_t(e)])];
  }
  int other_var(int e) const { return g_.edge_var[std::size_t(other_edge(e))]; }

  // The unary plus every incoming message.
  void node_potential(int s, std::vector<double>& theta) const {
    theta = g_.unary[std::size_t(s)];
    for (int e : g_.var_edges[std::size_t(s)])
      for (std::size_t k = 0; k < theta.size(); ++k) theta[k] += f2v_[std::size_t(e)][k];
  }

  void pass(bool forward) {
    const int n = int(g_.cards.size());
    std::vector<double> theta, pick;
    for (int step = 0; step < n; ++step) {
      const int s = forward ? step : n - 1 - step;
      node_potential(s, theta);
      if (forward) decode(s, pick);
      for (int e : g_.var_edges[std::size_t(s)]) {
        const int t = other_var(e);
        if (forward ? t < s : t > s) continue;
        auto& in = in_[std::size_t(e)];
        for (std::size_t k = 0; k < in.size(); ++k)
          in[k] = theta[k] == kNegInf ? kNegInf
                                      : gamma_[std::size_t(s)] * theta[k] - f2v_[std::size_t(e)][k];
        const int out = other_edge(e);
        detail::factor_to_variable(g_, out, in_, Semiring::Max, o_.messages, f2v_[std::size_t(out)],
                                   kernels_);
        if (detail::normalise_log(f2v_[std::size_t(out)], Semiring::Max) == kNegInf)
          detail::throw_zero_probability(evidence_);
      }
    }
  }

  // x_s: the best state given the earlier variables' states and the later ones' messages.
  void decode(int s, std::vector<double>& pick) {
    pick = g_.unary[std::size_t(s)];
    for (int e : g_.var_edges[std::size_t(s)]) {
      const int t = other_var(e);
      if (t > s) {
        for (std::size_t k = 0; k < pick.size(); ++k) pick[k] += f2v_[std::size_t(e)][k];
        continue;
      }
      const BPFactor& f = g_.factors[std::size_t(g_.edge_factor[std::size_t(e)])];
      for (std::size_t k = 0; k < pick.size(); ++k) {
        if (pick[k] == kNegInf) continue;
        x_[std::size_t(s)] = int(k);
        pick[k] += detail::factor_log_value(f, x_);
      }
    }
    x_[std::size_t(s)] = int(std::max_element(pick.begin(), pick.end()) - pick.begin());
  }

  // The sum of the maxima of the reparametrised terms (see the top of the file).
  double current_bound() {
    std::vector<std::vector<double>> theta(g_.cards.size());
    for (std::size_t s = 0; s < theta.size(); ++s) theta[s] = g_.unary[s];
    std::vector<double> folded;
    for (const BPFactor& f : g_.factors) {
      // Positions: `lo` the earlier variable, `hi` the later one.
      const int lo_pos = f.vars[0] < f.vars[1] ? 0 : 1, hi_pos = 1 - lo_pos;
      const int lo = f.edges[std::size_t(lo_pos)], hi = f.edges[std::size_t(hi_pos)];
      auto& in = in_[std::size_t(lo)];
      for (std::size_t k = 0; k < in.size(); ++k) {
        const double m = f2v_[std::size_t(lo)][k];
        in[k] = m == kNegInf ? kNegInf : -m;
      }
      folded.resize(f2v_[std::size_t(hi)].size());
      detail::factor_to_variable(g_, hi, in_, Semiring::Max, o_.messages, folded, kernels_);
      auto& th = theta[std::size_t(f.vars[std::size_t(hi_pos)])];
      for (std::size_t k = 0; k < th.size(); ++k) th[k] += folded[k];
      auto& tl = theta[std::size_t(f.vars[std::size_t(lo_pos)])];
      for (std::size_t k = 0; k < tl.size(); ++k) tl[k] += f2v_[std::size_t(lo)][k];
    }
    double b = g_.log_constant;
    for (const auto& th : theta) b += detail::max_of(th);
    return b;
  }

  const BPGraph& g_;
  const Evidence& evidence_;
  const TrwsOptions& o_;
  std::vector<std::vector<double>> f2v_;  // factor-to-variable messages, by edge
  std::vector<std::vector<double>> in_;   // a factor's input from a variable, by edge
  std::vector<double> gamma_;
  std::vector<int> x_;  // the assignment being decoded
  detail::KernelCounts kernels_;
};

}  // namespace

InferenceResult trws(const FactorGraph& graph, const Evidence& evidence,
                     const TrwsOptions& options) {
  const BPGraph g = detail::make_bp_graph(graph, evidence);
  return Trws(g, evidence, options).run();
}

InferenceResult trws(const PairwiseMRF& mrf, const Evidence& evidence, const TrwsOptions& options) {
  const BPGraph g = detail::make_bp_graph(mrf, evidence);
  return Trws(g, evidence, options).run();
}

}  // namespace pgm
