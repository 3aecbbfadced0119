#pragma once
// Loopy belief propagation on factor graphs and pairwise MRFs: sum- or max-product, flooding or
// residual schedule, damping, tolerance and an iteration cap. The result says whether it converged,
// after how many iterations, and with what final residual; `exact` is always false.

#include <cstddef>
#include <string>

#include "pgm/evidence.hpp"
#include "pgm/graph.hpp"
#include "pgm/infer/result.hpp"

namespace pgm {

enum class LoopySchedule {
  Flooding,  // every message from the previous iteration's messages
  Residual,  // always the message that would change most next (Elidan et al. 2006)
};
const char* to_string(LoopySchedule schedule);  // "flooding", "residual"
// "flooding" or "residual"; throws Error otherwise.
LoopySchedule loopy_schedule_from_string(const std::string& name);

struct LoopyBPOptions {
  LoopySchedule schedule = LoopySchedule::Residual;
  double tolerance = 1e-9;  // stop when the largest message change (max-norm) is below this
  std::size_t max_iterations = 10000;  // one iteration: as many updates as there are messages
  double damping = 0.0;  // 0: none; new = (1 - damping) * computed + damping * old (log space)
  MessageOptions messages;
};

InferenceResult loopy_bp(const FactorGraph& graph, const Evidence& evidence, Semiring semiring,
                         const LoopyBPOptions& options = {});
InferenceResult loopy_bp(const PairwiseMRF& mrf, const Evidence& evidence, Semiring semiring,
                         const LoopyBPOptions& options = {});

}  // namespace pgm
