#pragma once
// Sequential tree-reweighted message passing (TRW-S, Kolmogorov 2006) for MAP on pairwise models:
// an assignment, and an upper bound on the log score of every assignment, so the gap between
// them says how far from optimal the answer can be (a gap of 0 proves it optimal).
//
// Messages go through each potential's own max-product kernel, so computed potentials
// (DistancePotential, SeparablePotential) at many states cost what they cost in BP.

#include <cstddef>

#include "pgm/evidence.hpp"
#include "pgm/graph.hpp"
#include "pgm/infer/result.hpp"
#include "pgm/pairwise.hpp"

namespace pgm {

struct TrwsOptions {
  std::size_t max_iterations = 200;  // one iteration: a forward and a backward pass
  // Stop when the gap (bound - best score) or the bound's improvement over an iteration is below
  // this, relative to max(1, |bound|).
  double tolerance = 1e-9;
  MessageOptions messages;
};

// MAP only. InferenceResult: `map` the best assignment found, `log_z` its log score, `bound` an
// upper bound on the log score of any assignment, `exact` true when the gap closed (within the
// tolerance), `beliefs` the normalised reparametrised node potentials (approximate
// max-marginals). Throws ModelError for a factor over more than two variables.
InferenceResult trws(const FactorGraph& graph, const Evidence& evidence,
                     const TrwsOptions& options = {});
InferenceResult trws(const PairwiseMRF& mrf, const Evidence& evidence,
                     const TrwsOptions& options = {});

}  // namespace pgm
