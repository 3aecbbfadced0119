#pragma once
// Learning a Bayesian network's tables from data with missing values: expectation-maximisation
// (Dempster, Laird and Rubin 1977). The E-step takes each sample's expected counts from the
// junction tree's exact family marginals given what the sample observed (a complete sample is
// counted directly); the M-step sets each table row to its normalised counts plus a Dirichlet
// pseudo-count. Each iteration never lowers the objective, the data's log-likelihood plus the
// prior's log density (a property that a test checks).

#include <cstddef>
#include <vector>

#include "pgm/infer/junction_tree.hpp"
#include "pgm/io/samples_csv.hpp"
#include "pgm/learn/bayes_net.hpp"

namespace pgm {

struct EmOptions {
  // Added to every table entry's expected count: a Dirichlet prior with parameters 1 +
  // pseudo_count, so EM finds its mode. 0 is maximum likelihood: a table row with no data then
  // keeps its starting values.
  double pseudo_count = 1.0;
  std::size_t max_iterations = 100;  // M-steps at most
  // Stops when an iteration gains less than tolerance * (1 + |objective|).
  double tolerance = 1e-9;
  JunctionTreeOptions inference;  // for the samples with missing values
};

struct EmResult {
  BayesNet net;  // the last tables evaluated
  // For the starting tables and after each M-step: ln P(data) = sum over samples of ln P(the
  // sample's observed values), and the objective EM climbs, ln P(data) + pseudo_count * (sum of
  // ln theta over every table entry). Both traces have iterations + 1 entries.
  std::vector<double> log_likelihood, objective;
  std::size_t iterations = 0;  // M-steps done
  bool converged = false;      // false when it stopped at max_iterations
};

// Throws EvidenceError when `data` names a variable the network lacks or a state out of range,
// or when a sample has probability zero under the starting tables (with pseudo_count 0 and
// zeros in them); MemoryBudgetError when a junction tree would exceed `options.inference`.
EmResult learn_em(const BayesNet& start, const Samples& data, const EmOptions& options = {});

}  // namespace pgm
