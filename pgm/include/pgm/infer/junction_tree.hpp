#pragma once
// Exact inference for models of small treewidth: variables are eliminated in min-fill order into a
// tree of cliques, on which two passes of message passing give exact marginals (sum) or
// max-marginals and the MAP assignment (max), and log Z.
//
// Hard evidence and variables with one state are taken out first (every factor on them is
// reduced); soft evidence multiplies a unary into a clique. The elimination order is the cheapest
// (fewest clique table entries in all) of greedy min-fill, weighted min-fill and min-weight, and
// of a few seeded random tie-breaks of the first two. Everything is computed in log space, so
// zeros stay exact and products of thousands of factors neither underflow nor overflow, and the
// result does not depend on the number of OpenMP threads.

#include <cstddef>
#include <vector>

#include "pgm/evidence.hpp"
#include "pgm/graph.hpp"
#include "pgm/infer/result.hpp"

namespace pgm {

struct JunctionTreeOptions {
  // The largest clique table allowed, in bytes; a model that needs more is refused with a
  // MemoryBudgetError naming the table size.
  std::size_t max_clique_bytes = std::size_t{1} << 30;
  // All clique tables together. (The propagation holds one clique table at a time plus the
  // separator messages, so its actual peak is usually far below this total.)
  std::size_t max_total_bytes = std::size_t{8} << 30;
  // Also the distribution of every factor's variables (InferenceResult::factor_beliefs), read off
  // the calibrated clique that holds the factor: what EM's expected counts need.
  bool factor_beliefs = false;
};

// Facts about the clique tree the algorithm would build, without building the tables.
struct JunctionTreePlan {
  // Every variable once: the evidence and single-state variables first (they cost nothing), then
  // the others in the order they are eliminated.
  std::vector<int> elimination_order;
  std::size_t width = 0;  // largest clique size minus one
  std::size_t largest_clique_states = 0;
  std::size_t total_states = 0;  // all clique tables together (saturates at SIZE_MAX)
  std::size_t largest_clique_bytes() const { return largest_clique_states * sizeof(double); }
  std::size_t total_bytes() const { return total_states * sizeof(double); }
};

// Plans the tree for `graph` with `evidence` (hard evidence removes variables first). Throws
// EvidenceError on evidence out of range and ModelError on a NaN or +inf log value.
JunctionTreePlan plan_junction_tree(const FactorGraph& graph, const Evidence& evidence);

// Exact beliefs (each variable's from the smallest clique or separator that holds it; evidence
// variables as a 0/1 indicator) and log Z. Under Max also a full MAP assignment, decoded
// top-down so that it is consistent under ties: its score (graph.log_score plus the soft
// evidence's log-likelihoods) equals log_z to rounding. Throws MemoryBudgetError before
// allocating any table when the plan exceeds `options`, EvidenceError when the evidence has
// probability zero, ModelError when the model gives every assignment probability zero.
InferenceResult junction_tree(const FactorGraph& graph, const Evidence& evidence, Semiring semiring,
                              const JunctionTreeOptions& options = {});

}  // namespace pgm
