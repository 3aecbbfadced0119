#pragma once
// Two-pass message passing on a clique tree, in log space, keeping only the messages.
//
// The collect pass (leaves to roots) builds each clique's table from its factors and its
// children's messages, sends its marginal on the separator to its parent, and drops the table.
// The distribute pass (roots to leaves, depth first) builds each table again, adds the message
// from the parent, which makes it the clique's (max-)marginal; reads the beliefs and the MAP
// choice off it, and sends each child its marginal on their separator divided by the child's own
// message. In log space the division is a subtraction, and 0/0 = 0 (where the child's message is
// zero, so is everything it multiplies) keeps zeros exact.
//
// Against Hugin propagation, which keeps every clique table between the passes, this builds
// each table twice but holds one at a time: memory is the separators plus the largest clique.
// Fresh memory is far from free (the first touch of a page faults; on the virtual machines this
// was measured on, about 1 ms per MB even with huge pages, several times what a pass over the
// table costs), and peak memory drops by the clique tables' total, 700 MB on some instances.
//
// A clique with many small neighbours (hundreds, in Markov-logic groundings) would cost one pass
// over its table per neighbour; instead small tables are summed into a few buckets first, and
// small marginals are taken from a few intermediate marginals.

#include <cstddef>
#include <span>
#include <vector>

#include "clique_tree.hpp"
#include "pgm/semiring.hpp"
#include "table_memory.hpp"

namespace pgm::detail {

// A log table over some of the tree's variables, in any layout: for each of its variables (by
// ascending rank) the stride in `values`.
struct RankedTable {
  std::vector<int> vars;            // ascending ranks
  std::vector<std::size_t> stride;  // per variable
  std::span<const double> values;
};

class TreePropagation {
 public:
  // Each factor goes to the home clique of its earliest-eliminated variable. The factors'
  // values must outlive this object.
  TreePropagation(const CliqueTree& tree, Semiring semiring, std::span<const RankedTable> factors);

  // Leaves to roots. Returns the sum over the roots of log Z (Sum) or of the maximum (Max).
  double collect();

  struct Marginals {
    // Log (max-)marginal of every variable, by rank, each from the smallest table that holds it
    // (a clique or a separator); unnormalised.
    std::vector<std::vector<double>> log_beliefs;
    // Under Max: a MAP assignment by rank. Each clique takes its best entry consistent with what
    // its parent chose, which is what the parent's message assumed, so ties cannot make the
    // choices disagree.
    std::vector<int> map;
    // With distribute(true): the log (max-)marginal of each factor given at construction, over
    // its variables in its own layout (`stride`); unnormalised. Empty otherwise.
    std::vector<std::vector<double>> factor_log_beliefs;
  };
  // Roots to leaves, after collect.
  Marginals distribute(bool factor_beliefs = false);

 private:
  // The clique's table from its factors and its children's messages, in `buffer_`.
  void build(std::size_t c);
  std::span<const int> separator_vars(std::size_t c) const;

  const CliqueTree& t_;
  Semiring semiring_;
  std::vector<std::vector<RankedTable>> homed_;        // factors per clique
  std::vector<std::vector<std::size_t>> homed_index_;  // their indices among the factors
  std::size_t num_factors_;
  std::vector<std::size_t> separator_states_;  // per clique
  std::vector<Table> up_;                      // per clique: its message to its parent
  Table buffer_;                               // the clique table being worked on
};

}  // namespace pgm::detail
