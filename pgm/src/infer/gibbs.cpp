// Gibbs sampling (gibbs.hpp) over the BP graph: evidence is already in the unaries, so an
// observed variable's conditional puts all its mass on the observed state.

#include "pgm/infer/gibbs.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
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

// Beyond this many states in all, the convergence statistics (three numbers per state, batch
// means per chain) are not kept and R-hat and the ESS are NaN.
constexpr std::size_t kMaxTrackedStates = 1 << 16;
constexpr std::size_t kBatches = 20;  // batch means for the effective sample size
constexpr int kStartAttempts = 100;   // random greedy orders tried for a chain's start
// A state probability whose within-chain variance is below this is taken as constant: the
// statistics of probabilities near 0 or 1 are rounding.
constexpr double kMinVariance = 1e-14;

// Per chain and state: the sum of its conditional probability over kept sweeps (the marginal,
// unnormalised); for tracked states also the sum of its square and the sum in each batch.
struct ChainStats {
  std::vector<double> sum, sum_sq, batch;  // batch: state-major, kBatches per state
};

// Variables drawn jointly, and the factors that touch any of them.
struct Block {
  std::vector<int> vars;
  std::vector<int> factors;
  std::size_t states = 1;
};

class Sampler {
 public:
  Sampler(const BPGraph& g, const GibbsOptions& o)
      : g_(g), o_(o), factors_of_(g.cards.size()), block_of_(g.cards.size(), -1) {
    for (std::size_t f = 0; f < g.factors.size(); ++f)
      for (int v : g.factors[f].vars) factors_of_[std::size_t(v)].push_back(int(f));
    offset_.push_back(0);
    for (int c : g.cards) offset_.push_back(offset_.back() + std::size_t(c));
    track_ = offset_.back() <= kMaxTrackedStates;
    if (o.block_states > 0) make_blocks();
  }

  std::size_t num_states() const { return offset_.back(); }
  bool tracked() const { return track_; }

  // One chain's sums (indexed by state offset).
  void run_chain(std::size_t chain, ChainStats& stats) const {
    std::mt19937_64 rng(o_.seed + chain);
    std::vector<int> x(g_.cards.size(), 0);
    std::vector<double> cond, joint;
    start(x, rng, cond);
    const std::size_t n = num_states();
    stats.sum.assign(n, 0.0);
    if (track_) {
      stats.sum_sq.assign(n, 0.0);
      stats.batch.assign(n * kBatches, 0.0);
    }
    const std::size_t thin = std::max<std::size_t>(o_.thin, 1);
    const std::size_t sweeps = o_.burn_in + o_.samples * thin;
    const std::size_t per_batch = std::max<std::size_t>(o_.samples / kBatches, 1);
    for (std::size_t sweep = 0, kept = 0; sweep < sweeps; ++sweep) {
      const bool keep = sweep >= o_.burn_in && (sweep - o_.burn_in) % thin == 0;
      const std::size_t batch = std::min(kept / per_batch, kBatches - 1);
      for (std::size_t v = 0; v < x.size(); ++v) {
        if (const int b = block_of_[v]; b >= 0) {  // a block, at its first variable
          const Block& block = blocks_[std::size_t(b)];
          if (block.vars.front() != int(v)) continue;
          draw_block(block, x, joint, rng);
          if (!keep) continue;
          for (std::size_t i = 0; i < block.vars.size(); ++i) {
            block_marginal(block, i, joint, cond);
            record(std::size_t(block.vars[i]), cond, batch, stats);
          }
          continue;
        }
        conditional(int(v), x, cond, false);
        const double z = detail::log_sum_exp(cond);
        // The current state keeps positive probability: z is finite.
        for (double& c : cond) c = std::exp(c - z);
        x[v] = draw(cond, rng);
        if (keep) record(v, cond, batch, stats);
      }
      if (keep) ++kept;
    }
  }

 private:
  // Adds a kept sweep's distribution of variable v to the chain's sums.
  void record(std::size_t v, const std::vector<double>& p, std::size_t batch,
              ChainStats& stats) const {
    for (std::size_t k = 0; k < p.size(); ++k) {
      const std::size_t i = offset_[v] + k;
      stats.sum[i] += p[k];
      if (!track_) continue;
      stats.sum_sq[i] += p[k] * p[k];
      stats.batch[i * kBatches + batch] += p[k];
    }
  }

  // Blocks from the factors in order: over 2+ variables, at most block_states joint states,
  // none of their variables in an earlier block.
  void make_blocks() {
    for (const BPFactor& f : g_.factors) {
      if (f.vars.size() < 2) continue;
      std::size_t states = 1;
      bool fits = true;
      for (int v : f.vars) {
        fits &= block_of_[std::size_t(v)] < 0;
        states = std::min(states * std::size_t(g_.cards[std::size_t(v)]), o_.block_states + 1);
      }
      if (!fits || states > o_.block_states) continue;
      Block b;
      b.vars = f.vars;
      std::sort(b.vars.begin(), b.vars.end());
      b.states = states;
      for (int v : b.vars) {
        block_of_[std::size_t(v)] = int(blocks_.size());
        for (int fi : factors_of_[std::size_t(v)])
          if (std::find(b.factors.begin(), b.factors.end(), fi) == b.factors.end())
            b.factors.push_back(fi);
      }
      blocks_.push_back(std::move(b));
    }
  }

  // Sets the block's variables to joint state s (the last variable fastest).
  void set_block(const Block& b, std::size_t s, std::vector<int>& x) const {
    for (std::size_t i = b.vars.size(); i-- > 0;) {
      const auto card = std::size_t(g_.cards[std::size_t(b.vars[i])]);
      x[std::size_t(b.vars[i])] = int(s % card);
      s /= card;
    }
  }

  // Draws the block's variables jointly given the rest; `joint` keeps their distribution.
  void draw_block(const Block& b, std::vector<int>& x, std::vector<double>& joint,
                  std::mt19937_64& rng) const {
    joint.assign(b.states, 0.0);
    for (std::size_t s = 0; s < b.states; ++s) {
      set_block(b, s, x);
      double lp = 0.0;
      for (int v : b.vars) lp += g_.unary[std::size_t(v)][std::size_t(x[std::size_t(v)])];
      for (int fi : b.factors) {
        if (lp == kNegInf) break;
        lp += detail::factor_log_value(g_.factors[std::size_t(fi)], x);
      }
      joint[s] = lp;
    }
    // The current joint state keeps positive probability: z is finite.
    const double z = detail::log_sum_exp(joint);
    for (double& p : joint) p = std::exp(p - z);
    set_block(b, std::size_t(draw(joint, rng)), x);
  }

  // The distribution of the block's i-th variable under its joint distribution.
  void block_marginal(const Block& b, std::size_t i, const std::vector<double>& joint,
                      std::vector<double>& out) const {
    std::size_t stride = 1;
    for (std::size_t j = i + 1; j < b.vars.size(); ++j)
      stride *= std::size_t(g_.cards[std::size_t(b.vars[j])]);
    const auto card = std::size_t(g_.cards[std::size_t(b.vars[i])]);
    out.assign(card, 0.0);
    for (std::size_t s = 0; s < joint.size(); ++s) out[s / stride % card] += joint[s];
  }

  // log p(x_v = k | the others) up to a constant. With `assigned` given, only the factors whose
  // other variables are all assigned count (the start).
  void conditional(int v, std::vector<int>& x, std::vector<double>& out, bool partial,
                   const std::vector<char>* assigned = nullptr) const {
    out = g_.unary[std::size_t(v)];
    const int keep = x[std::size_t(v)];
    for (int fi : factors_of_[std::size_t(v)]) {
      const BPFactor& f = g_.factors[std::size_t(fi)];
      if (partial && std::any_of(f.vars.begin(), f.vars.end(),
                                 [&](int u) { return u != v && !(*assigned)[std::size_t(u)]; }))
        continue;
      for (std::size_t k = 0; k < out.size(); ++k) {
        if (out[k] == kNegInf) continue;
        x[std::size_t(v)] = int(k);
        out[k] += detail::factor_log_value(f, x);
      }
    }
    x[std::size_t(v)] = keep;
  }

  // Each variable in turn, in a random order, from its distribution given those already drawn:
  // a start of positive probability wherever the model's zeros allow one greedily. A model with
  // many zeros can leave a variable no state; then another order is tried.
  void start(std::vector<int>& x, std::mt19937_64& rng, std::vector<double>& cond) const {
    std::vector<int> order(x.size());
    for (std::size_t v = 0; v < order.size(); ++v) order[v] = int(v);
    for (int attempt = 0; attempt < kStartAttempts; ++attempt) {
      for (std::size_t i = order.size(); i > 1; --i)  // Fisher-Yates, written out: portable
        std::swap(order[i - 1], order[std::size_t(rng() % i)]);
      std::vector<char> assigned(x.size(), 0);
      bool stuck = false;
      for (int v : order) {
        conditional(v, x, cond, true, &assigned);
        const double z = detail::log_sum_exp(cond);
        if (z == kNegInf) {
          stuck = true;
          break;
        }
        for (double& c : cond) c = std::exp(c - z);
        x[std::size_t(v)] = draw(cond, rng);
        assigned[std::size_t(v)] = 1;
      }
      if (!stuck) return;
    }
    throw ModelError("Gibbs: no start of positive probability found in " +
                     std::to_string(kStartAttempts) +
                     " random greedy orders (the model's zeros leave a variable no state)");
  }

  // A state from a distribution summing to 1 (the last state with mass takes rounding).
  static int draw(const std::vector<double>& p, std::mt19937_64& rng) {
    const double u = double(rng() >> 11) * 0x1.0p-53;
    double acc = 0.0;
    int last = 0;
    for (std::size_t k = 0; k < p.size(); ++k) {
      if (p[k] <= 0.0) continue;
      acc += p[k];
      last = int(k);
      if (u < acc) return last;
    }
    return last;
  }

  const BPGraph& g_;
  const GibbsOptions& o_;
  std::vector<std::vector<int>> factors_of_;
  std::vector<int> block_of_;  // per variable: its block, or -1
  std::vector<Block> blocks_;
  std::vector<std::size_t> offset_;  // first state index of each variable
  bool track_ = false;
};

// R-hat (Gelman-Rubin) and the effective sample size from batch means, worst over the tracked
// states whose probability varies.
void diagnose(const std::vector<ChainStats>& stats, const GibbsOptions& o, InferenceResult& r) {
  const double m = double(stats.size()), n = double(o.samples);
  if (stats.size() < 2 || o.samples < 2 * kBatches) return;
  const double per_batch = std::floor(n / double(kBatches));
  double worst_r = 1.0, least_ess = m * n;
  bool any = false;
  for (std::size_t i = 0; i < stats[0].sum.size(); ++i) {
    double w = 0.0, mean_all = 0.0, batch_var = 0.0;
    std::vector<double> means;
    for (const ChainStats& c : stats) {
      const double mean = c.sum[i] / n;
      means.push_back(mean);
      mean_all += mean / m;
      w += std::max(0.0, (c.sum_sq[i] - n * mean * mean) / (n - 1.0)) / m;
      // The last batch also holds the remainder of n / kBatches: its mean uses its own size.
      for (std::size_t b = 0; b < kBatches; ++b) {
        const double size = b + 1 < kBatches ? per_batch : n - per_batch * double(kBatches - 1);
        batch_var += std::pow(c.batch[i * kBatches + b] / size - mean, 2) * size;
      }
    }
    double between = 0.0;  // B / n: the variance of the chain means
    for (double mean : means) between += std::pow(mean - mean_all, 2) / (m - 1.0);
    if (w <= kMinVariance) {
      if (between > kMinVariance) worst_r = std::numeric_limits<double>::infinity();
      continue;  // a constant: an evidence variable or a state nothing moves
    }
    any = true;
    worst_r = std::max(worst_r, std::sqrt(((n - 1.0) / n * w + between) / w));
    // Integrated autocorrelation time from the batch means, pooled over chains.
    const double tau = batch_var / (m * (double(kBatches) - 1.0)) / w;
    least_ess = std::min(least_ess, m * n / std::max(tau, 1.0 / (m * n)));
  }
  r.r_hat = worst_r;
  if (any) r.ess = std::min(least_ess, m * n);
}

InferenceResult run(const BPGraph& g, const GibbsOptions& o) {
  if (o.chains == 0 || o.samples == 0) throw Error("Gibbs needs at least one chain and sample");
  const Sampler sampler(g, o);
  std::vector<ChainStats> stats(o.chains);
  std::vector<std::string> errors(o.chains);
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t c = 0; c < o.chains; ++c) {
    try {
      sampler.run_chain(c, stats[c]);
    } catch (const Error& e) {
      errors[c] = e.what();
    }
  }
  for (const std::string& e : errors)
    if (!e.empty()) throw ModelError(e);
  InferenceResult r;
  r.semiring = Semiring::Sum;
  r.algorithm = "gibbs";
  r.exact = false;
  r.log_z = std::numeric_limits<double>::quiet_NaN();
  r.iterations = o.burn_in + o.samples * std::max<std::size_t>(o.thin, 1);
  r.beliefs.resize(g.cards.size());
  std::size_t offset = 0;
  for (std::size_t v = 0; v < g.cards.size(); ++v) {
    auto& b = r.beliefs[v];
    b.assign(std::size_t(g.cards[v]), 0.0);
    for (const ChainStats& chain : stats)  // chains in order: the same sum on any thread count
      for (std::size_t k = 0; k < b.size(); ++k) b[k] += chain.sum[offset + k];
    double total = 0.0;
    for (double p : b) total += p;
    for (double& p : b) p /= total;
    offset += b.size();
  }
  if (sampler.tracked()) diagnose(stats, o, r);
  r.converged = std::isfinite(r.r_hat) && r.r_hat < 1.1;
  return r;
}

}  // namespace

InferenceResult gibbs(const FactorGraph& graph, const Evidence& evidence,
                      const GibbsOptions& options) {
  return run(detail::make_bp_graph(graph, evidence), options);
}

InferenceResult gibbs(const PairwiseMRF& mrf, const Evidence& evidence,
                      const GibbsOptions& options) {
  return run(detail::make_bp_graph(mrf, evidence), options);
}

}  // namespace pgm
