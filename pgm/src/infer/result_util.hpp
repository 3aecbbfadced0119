#pragma once
// Pieces every inference algorithm needs to finish its result.

#include <cmath>
#include <span>
#include <vector>

#include "../log_math.hpp"
#include "log_kernels.hpp"
#include "pgm/error.hpp"
#include "pgm/evidence.hpp"

namespace pgm::detail {

// exp(x - logsumexp(x)): a log vector as a distribution summing to 1.
inline std::vector<double> normalised_exp(std::span<const double> log_values) {
  const double z = log_sum_exp(log_values);
  std::vector<double> p(log_values.size(), 0.0);
  if (z == kNegInf) return p;
  exp_shifted(log_values.data(), z, p.data(), p.size());
  return p;
}

// Every assignment has probability zero: say why, never return NaN.
[[noreturn]] inline void throw_zero_probability(const Evidence& evidence) {
  if (!evidence.empty()) throw EvidenceError("the evidence has probability zero under the model");
  throw ModelError("the model gives every assignment probability zero");
}

}  // namespace pgm::detail
