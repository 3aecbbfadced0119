#pragma once
// The innermost loops of log-space table arithmetic, over contiguous runs of doubles.
//
// Most of the junction tree's time goes into log-sum-exp; exp and log are the polynomials of
// vector_math.hpp. The kernels are compiled for AVX-512, AVX2 and baseline x86-64 and the loader
// picks one for the machine; results are the same whatever the number of threads.

#include <cstddef>

#include "../vector_math.hpp"

namespace pgm::detail {

// max(x[0..n)); -inf for n == 0.
double run_max(const double* x, std::size_t n);
// m[i] = max(m[i], x[i]).
void max_into(const double* x, double* m, std::size_t n);
// sum of exp(x[i] - m), for m >= every x[i]; m finite.
double run_sum_exp(const double* x, double m, std::size_t n);
// acc[i] += exp(x[i] - m[i]) for m[i] >= x[i]; adds 0 where m[i] == -inf.
void accumulate_exp(const double* x, const double* m, double* acc, std::size_t n);
// out[i] = exp(x[i] - m), for m >= every x[i]; m finite.
void exp_shifted(const double* x, double m, double* out, std::size_t n);
// out[i] = m[i] + log(s[i]) where s[i] > 0, -inf where s[i] == 0: a log-sum-exp finished. Each
// s[i] is 0 or at least 1e-300 (a sum that includes its largest term, or guarded by the caller).
void finish_log_sums(const double* m, const double* s, double* out, std::size_t n);
// The same with one m for all.
void finish_log_sums(double m, const double* s, double* out, std::size_t n);

}  // namespace pgm::detail
