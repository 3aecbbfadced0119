#include "log_kernels.hpp"

#include <algorithm>
#include <limits>

namespace pgm::detail {

namespace {
constexpr double kNegInf = -std::numeric_limits<double>::infinity();
// Independent accumulators, so that reductions vectorise; summed in a fixed order.
constexpr std::size_t kLanes = 8;
}  // namespace

PGM_VECTOR_CLONES
double run_max(const double* x, std::size_t n) {
  double m[kLanes];
  for (double& v : m) v = kNegInf;
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes)
    for (std::size_t l = 0; l < kLanes; ++l) m[l] = x[i + l] > m[l] ? x[i + l] : m[l];
  for (; i < n; ++i) m[0] = x[i] > m[0] ? x[i] : m[0];
  double r = m[0];
  for (std::size_t l = 1; l < kLanes; ++l) r = m[l] > r ? m[l] : r;
  return r;
}

PGM_VECTOR_CLONES
void max_into(const double* x, double* m, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) m[i] = x[i] > m[i] ? x[i] : m[i];
}

PGM_VECTOR_CLONES
double run_sum_exp(const double* x, double m, std::size_t n) {
  double s[kLanes] = {};
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes)
    for (std::size_t l = 0; l < kLanes; ++l) s[l] += exp_nonpositive(x[i + l] - m);
  for (; i < n; ++i) s[0] += exp_nonpositive(x[i] - m);
  return ((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + s[7]));
}

PGM_VECTOR_CLONES
void accumulate_exp(const double* x, const double* m, double* acc, std::size_t n) {
  // Where m[i] is -inf so is x[i]: the difference is NaN, and exp_nonpositive(NaN) is 0.
  for (std::size_t i = 0; i < n; ++i) acc[i] += exp_nonpositive(x[i] - m[i]);
}

PGM_VECTOR_CLONES
void exp_shifted(const double* x, double m, double* out, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) out[i] = exp_nonpositive(x[i] - m);
}

PGM_VECTOR_CLONES
void finish_log_sums(const double* m, const double* s, double* out, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    const bool positive = s[i] > 0.0;
    const double l = log_normal(positive ? s[i] : 1.0);
    out[i] = positive ? m[i] + l : kNegInf;
  }
}

PGM_VECTOR_CLONES
void finish_log_sums(double m, const double* s, double* out, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    const bool positive = s[i] > 0.0;
    const double l = log_normal(positive ? s[i] : 1.0);
    out[i] = positive ? m + l : kNegInf;
  }
}

}  // namespace pgm::detail
