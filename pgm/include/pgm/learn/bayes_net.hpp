#pragma once
// A Bayesian network: one conditional probability table P(child | parents) per variable, over a
// directed acyclic graph. It is a FactorGraph whose factors say which variable is their child,
// so every inference algorithm runs on it unchanged; on top it can draw exact samples (forward
// sampling, parents before children) and learn its tables from data (learn/em.hpp).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "pgm/graph.hpp"
#include "pgm/io/uai.hpp"

namespace pgm {

class BayesNet {
 public:
  // `child[f]` is the child of factor f, one of its variables; the others are its parents.
  // Throws ModelError when a variable is the child of no factor or of two, when the parent
  // links form a cycle, or when a table's entries over its child do not sum to 1 (within 1e-6)
  // for some state of its parents.
  BayesNet(FactorGraph graph, std::vector<int> child);
  // From a BAYES model file: each factor's child is the last variable its scope lists. Throws
  // ModelError for a MARKOV model and for the cases above.
  static BayesNet from_uai(const UaiModel& model);
  // The same structure with uniform tables, whatever the file's tables hold (some BAYES files
  // fold evidence into them, so their rows do not sum to 1): a start for learning.
  static BayesNet structure_from_uai(const UaiModel& model);

  const FactorGraph& graph() const { return graph_; }
  std::size_t num_vars() const { return graph_.num_vars(); }
  int child(std::size_t f) const { return child_[f]; }
  std::size_t cpt_of(int var) const { return cpt_of_[std::size_t(var)]; }
  // Every variable once, each after its parents.
  const std::vector<int>& topological_order() const { return order_; }

  // The same network with other tables (in the same factor order and scopes), checked again.
  BayesNet with_tables(std::vector<TableFactor> tables) const;
  // The same network with every table row uniform over its child: a start for learning.
  BayesNet with_uniform_tables() const;
  // As a BAYES model, each scope listed parents first and child last.
  UaiModel to_uai() const;

 private:
  FactorGraph graph_;
  std::vector<int> child_;
  std::vector<std::size_t> cpt_of_;
  std::vector<int> order_;
};

// Joint samples first, ..., first + count - 1, one state per variable each, drawn exactly from
// the network (each variable from its table given its parents' drawn states). Sample i depends
// only on `seed` and i, so the answer is the same whatever the number of threads, and a long
// run can be drawn in blocks.
std::vector<std::vector<int>> forward_sample(const BayesNet& net, std::size_t count,
                                             std::uint64_t seed, std::size_t first = 0);

}  // namespace pgm
