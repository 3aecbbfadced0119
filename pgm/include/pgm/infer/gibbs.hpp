#pragma once
// Gibbs sampling for marginals (MAR) on any discrete model: each sweep draws every variable in
// turn from its distribution given all the others. Several independent chains, each from its own
// seed, so the answer is the same whatever the thread count.
//
// The marginals are Rao-Blackwellised: the average, over kept sweeps, of each variable's
// conditional distribution (not of 0/1 indicators), which has lower variance for the same
// samples. Convergence is reported across chains: the potential scale reduction R-hat
// (Gelman and Rubin; near 1 when the chains agree) and the effective sample size.

#include <cstddef>
#include <cstdint>

#include "pgm/evidence.hpp"
#include "pgm/graph.hpp"
#include "pgm/infer/result.hpp"

namespace pgm {

struct GibbsOptions {
  std::size_t chains = 4;
  std::size_t samples = 10000;  // kept sweeps per chain
  std::size_t burn_in = 1000;   // sweeps dropped at the start of each chain
  std::size_t thin = 1;         // keep every thin-th sweep
  std::uint64_t seed = 1;       // chain c uses seed + c
  // Block updates: every factor over two or more variables whose joint states number at most
  // this (and none of whose variables an earlier factor's block took) is a block, its variables
  // drawn jointly from their distribution given the rest, and their marginals Rao-Blackwellised
  // over the block. That crosses between the modes of a deterministic factor (an XOR, an OR
  // node) which single-site updates cannot leave. 0: single-site updates only.
  std::size_t block_states = 0;
};

// Sum only. InferenceResult: `beliefs` the marginal estimates, `log_z` NaN (Gibbs does not
// estimate it), `iterations` the sweeps per chain, `converged` whether R-hat is below 1.1
// (false when it is not computed: over 65,536 states), `r_hat` the largest R-hat and `ess` the
// smallest effective sample size over every variable's state probabilities (evidence variables
// and states of no spread left out; R-hat is infinite when chains stay in different states).
// A chain starts from a greedy draw in a random order; throws ModelError when 100 orders find
// no state of positive probability. Single-site updates cannot cross between the modes of
// deterministic factors (an OR node, a pedigree): R-hat far above 1 says so, and block updates
// (GibbsOptions::block_states) mend it where such factors are small.
InferenceResult gibbs(const FactorGraph& graph, const Evidence& evidence,
                      const GibbsOptions& options = {});
InferenceResult gibbs(const PairwiseMRF& mrf, const Evidence& evidence,
                      const GibbsOptions& options = {});

}  // namespace pgm
