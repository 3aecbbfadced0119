// Forward sampling: parents before children, each variable from its table's row.

#include <cmath>

#include "cpt_layout.hpp"
#include "pgm/learn/bayes_net.hpp"

namespace pgm {

namespace {

// SplitMix64: small, fast and good enough for sampling; one stream per sample, so that a
// sample does not depend on the others (nor on the thread that draws it).
struct SplitMix64 {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return double(next() >> 11) * 0x1.0p-53; }  // [0, 1)
};

}  // namespace

std::vector<std::vector<int>> forward_sample(const BayesNet& net, std::size_t count,
                                             std::uint64_t seed, std::size_t first) {
  const FactorGraph& g = net.graph();
  std::vector<detail::CptLayout> layouts;
  std::vector<std::vector<double>> probabilities;
  for (std::size_t f = 0; f < g.num_factors(); ++f) {
    layouts.emplace_back(g.factor(f), net.child(f));
    auto& p = probabilities.emplace_back();
    for (double x : g.factor(f).log_values()) p.push_back(std::exp(x));
  }
  std::vector<std::vector<int>> samples(count, std::vector<int>(g.num_vars(), 0));
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < count; ++i) {
    SplitMix64 rng{seed * 0xD1B54A32D192ED03ull + first + i};
    rng.next();  // decorrelate neighbouring streams
    auto& x = samples[i];
    for (int v : net.topological_order()) {
      const std::size_t f = net.cpt_of(v);
      const auto& layout = layouts[f];
      const auto& p = probabilities[f];
      const std::size_t base = layout.base_of(x);
      // The first state whose cumulative probability passes u; rounding can leave u above the
      // last sum, which then picks the last state of positive probability.
      const double u = rng.uniform();
      double cumulative = 0.0;
      int chosen = -1;
      for (int k = 0; k < layout.child_card; ++k) {
        const double pk = p[base + std::size_t(k) * layout.child_stride];
        if (pk <= 0.0) continue;
        chosen = k;
        cumulative += pk;
        if (u < cumulative) break;
      }
      x[std::size_t(v)] = chosen;
    }
  }
  return samples;
}

}  // namespace pgm
