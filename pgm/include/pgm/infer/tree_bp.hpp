#pragma once
// Pearl's belief propagation on trees and forests: one collect and one distribute pass give exact
// marginals and log Z (sum-product) or max-marginals and, by back-tracking, a MAP assignment that
// is consistent under ties (max-product).
//
// Works on a pairwise MRF (any PairwisePotential, so computed potentials at 24,000 states) and on
// a factor graph with factors of any arity whose factor graph is acyclic once factors contained
// in others are merged into them. A cyclic model is refused with UnsupportedError.

#include <optional>

#include "pgm/evidence.hpp"
#include "pgm/graph.hpp"
#include "pgm/infer/result.hpp"

namespace pgm {

struct TreeBPOptions {
  // Under Sum each message goes out weighted by what its receiver multiplies it by, as far as it
  // is known when it is sent (MessageOptions::target_weights): the receiver's unary and its
  // messages so far, which in the distribute pass is its whole belief but this message. With
  // sum_absolute_tolerance on (1e-5 here by default), kernels that skip work may then drop what
  // weighs below that fraction of the message's largest weighted entry (potentials.hpp states
  // the bound). On the 41-marker tree at 24,000 states that is 9x faster than the relative
  // tolerance alone, and every marginal stays within 3e-10 of it (bench/README.md). 0 keeps
  // only the relative tolerance.
  MessageOptions messages{.sum_absolute_tolerance = 1e-5, .target_weights = {}};
  // Root of each tree, where the MAP back-tracking starts; by default each component's variable
  // with the smallest index.
  std::optional<int> root;
  // Max-product only. Before the passes, drops every state that provably belongs to no MAP
  // assignment: x of variable v goes when
  //     unary_v(x) + sum over the other variables of their max unary
  //                + sum over the factors of their max (PairwisePotential::max_log_psi)  <  L,
  // L the score of a feasible assignment (a greedy pass down each tree). Dropped states are
  // treated like states evidence rules out, so the kernels skip them; the MAP and log_z do not
  // change, but the max-marginals of dropped states become 0. The count is in
  // InferenceResult::pruned_states. A factor whose max is unknown (+inf) turns pruning off.
  bool prune_for_map = false;
  // Max-product only: the collect pass and the back-tracking, no distribute pass. The MAP and
  // log_z are those of the full run; beliefs are left empty. Throws ModelError under Sum.
  bool map_only = false;
};

InferenceResult tree_bp(const PairwiseMRF& mrf, const Evidence& evidence, Semiring semiring,
                        const TreeBPOptions& options = {});
InferenceResult tree_bp(const FactorGraph& graph, const Evidence& evidence, Semiring semiring,
                        const TreeBPOptions& options = {});

// True when the factor graph (after merging factors contained in others) is a forest.
bool is_forest(const FactorGraph& graph);
bool is_forest(const PairwiseMRF& mrf);

}  // namespace pgm
