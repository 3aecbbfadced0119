#pragma once
// What every inference algorithm returns: one small, uniform answer.

#include <cstddef>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "pgm/semiring.hpp"

namespace pgm {

struct InferenceResult {
  Semiring semiring = Semiring::Sum;
  std::string algorithm;  // "tree_bp", "loopy_bp", "junction_tree", "brute_force", "trws", "gibbs"

  // One distribution per variable, each summing to 1: marginals under Sum, max-marginals under Max.
  // Evidence variables are a 0/1 indicator of their observed state.
  std::vector<std::vector<double>> beliefs;
  // Junction tree with JunctionTreeOptions::factor_beliefs: per factor of the graph, the
  // (max-)marginal of its variables in the factor's own layout, summing to 1 (evidence variables
  // at their observed states). Empty otherwise.
  std::vector<std::vector<double>> factor_beliefs;
  // Max only: a full assignment (evidence variables at their observed states).
  std::vector<int> map;
  // Sum: ln Z, the log of the sum over assignments consistent with the evidence of the product of
  // all potentials and likelihoods. Max: ln of the product at the MAP assignment.
  // Approximate algorithms give their estimate (the Bethe free energy for loopy BP).
  double log_z = 0.0;
  // Max, TRW-S only: an upper bound on ln of the product at any assignment, so the answer's
  // log_z is within bound - log_z of the optimum. NaN when not computed.
  double bound = std::numeric_limits<double>::quiet_NaN();
  // Gibbs only: the largest R-hat across chains and the smallest effective sample size over
  // the state probabilities; NaN when not computed.
  double r_hat = std::numeric_limits<double>::quiet_NaN();
  double ess = std::numeric_limits<double>::quiet_NaN();

  bool exact = false;     // true when the answer is exact, not an approximation
  bool converged = true;  // false when an iterative algorithm stopped at its iteration cap
  std::size_t iterations = 0;
  double residual = 0.0;  // the last largest message change (iterative algorithms)

  // How many messages each kernel computed (kernel name -> count).
  std::map<std::string, std::size_t> kernels;
  // States dropped by a proof that they are in no MAP assignment (TreeBPOptions::prune_for_map).
  std::size_t pruned_states = 0;
};

}  // namespace pgm
