#pragma once
// Candidate pruning for MAP: drops states that provably belong to no MAP assignment.
//
// With L the score of any feasible assignment, a state x of variable v whose best conceivable
// score  unary_v(x) + sum over the other variables of their max unary + sum over the factors of
// their max  is below L cannot be in a MAP assignment (whose score is at least L). Its unary
// becomes -inf, as if evidence ruled it out, so message kernels skip it.

#include <cstddef>
#include <span>

#include "bp_graph.hpp"

namespace pgm::detail {

// A node of the bipartite tree in breadth-first order from a root: a variable or a factor, and
// the edge to its parent (-1 at a root).
struct TreeNode {
  int var = -1, factor = -1;
  int parent_edge = -1;
};

// Prunes g's unaries given the breadth-first order of every tree of the forest; returns the
// number of states dropped (0 when some factor's max is unknown or no feasible assignment was
// found).
std::size_t prune_for_map(BPGraph& g, std::span<const TreeNode> order);

}  // namespace pgm::detail
