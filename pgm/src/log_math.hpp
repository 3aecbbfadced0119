#pragma once
// Small log-space helpers shared by the engine's sources.

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "infer/log_kernels.hpp"

namespace pgm::detail {

inline constexpr double kNegInf = -std::numeric_limits<double>::infinity();

// log(exp(a) + exp(b)) without overflow; -inf is the additive identity.
inline double log_add(double a, double b) {
  if (a < b) std::swap(a, b);
  if (b == kNegInf) return a;
  return a + std::log1p(std::exp(b - a));
}

inline double max_of(std::span<const double> x) {
  double m = kNegInf;
  for (double v : x) m = std::max(m, v);
  return m;
}

// log(sum(exp(x))); -inf for an empty or all -inf input.
inline double log_sum_exp(std::span<const double> x) {
  const double m = max_of(x);
  if (m == kNegInf || !std::isfinite(m)) return m;
  return m + std::log(run_sum_exp(x.data(), m, x.size()));  // vectorised: 2M exps a 24K tree
}

}  // namespace pgm::detail
