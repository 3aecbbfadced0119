#pragma once
// Helpers shared by the on-the-fly potentials' message kernels.

#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "../log_math.hpp"
#include "pgm/error.hpp"
#include "pgm/pairwise.hpp"
#include "pgm/potentials.hpp"

namespace pgm::detail {

// With this many live sources or fewer (hard evidence), a direct loop over them beats any index.
inline constexpr int kFewLiveSources = 16;

[[noreturn]] inline void throw_unsupported(const PairwisePotential& psi, MessageKernel kernel) {
  throw UnsupportedError("the " + psi.name() + " potential has no '" + to_string(kernel) +
                         "' message kernel");
}

inline void check_message_sizes(const PairwisePotential& psi, Direction dir,
                                std::span<const double> in, std::span<const double> out) {
  const bool forward = dir == Direction::RowToCol;
  const std::size_t n_src = std::size_t(forward ? psi.rows() : psi.cols());
  const std::size_t n_dst = std::size_t(forward ? psi.cols() : psi.rows());
  if (in.size() != n_src || out.size() != n_dst)
    throw ModelError("message sizes (" + std::to_string(in.size()) + " in, " +
                     std::to_string(out.size()) + " out) do not match the " +
                     std::to_string(psi.rows()) + " x " + std::to_string(psi.cols()) + " " +
                     psi.name() + " potential");
}

// Target weights are one per target, each finite or -inf; the absolute tolerance finite, >= 0.
inline void check_target_weights(const MessageOptions& options, std::size_t targets) {
  if (!(options.sum_absolute_tolerance >= 0.0) || !std::isfinite(options.sum_absolute_tolerance))
    throw ModelError("the sum absolute tolerance must be finite and not negative");
  const auto& w = options.target_weights;
  if (w.empty()) return;
  if (w.size() != targets)
    throw ModelError("message target weights: " + std::to_string(w.size()) + " for " +
                     std::to_string(targets) + " target states");
  for (std::size_t t = 0; t < w.size(); ++t)
    if (std::isnan(w[t]) || w[t] == INFINITY)
      throw ModelError("message target weight " + std::to_string(t) + " is not finite or -inf");
}

inline void check_profile(const GaussianProfile& f) {
  if (!std::isfinite(f.a) || !std::isfinite(f.delta) || !(f.delta > 0.0) ||
      !std::isfinite(1.0 / (2.0 * f.delta * f.delta)))
    throw ModelError(
        "a Gaussian profile needs a finite target distance and a positive width, got a = " +
        std::to_string(f.a) + ", delta = " + std::to_string(f.delta));
}

// The source states whose message entry is not -inf.
inline std::vector<int> live_states(std::span<const double> in) {
  std::vector<int> live;
  for (std::size_t s = 0; s < in.size(); ++s)
    if (in[s] != kNegInf) live.push_back(static_cast<int>(s));
  return live;
}

// out[t] = (+) over the listed sources s of in[s] + value(s, t), in double; argmax (when not
// empty) gets the first source reaching the max. O(live x targets).
template <class Value>
void direct_message(std::span<const int> live, Semiring semiring, std::span<const double> in,
                    std::span<double> out, std::span<int> argmax, const Value& value) {
  for (std::size_t t = 0; t < out.size(); ++t) {
    double m = kNegInf;
    int arg = -1;
    for (int s : live) {
      const double v = in[std::size_t(s)] + value(s, int(t));
      if (v > m) m = v, arg = s;
    }
    if (semiring == Semiring::Sum && m != kNegInf) {
      double sum = 0.0;
      for (int s : live) sum += std::exp(in[std::size_t(s)] + value(s, int(t)) - m);
      m += std::log(sum);
    }
    out[t] = m;
    if (!argmax.empty()) argmax[t] = arg;
  }
}

// How far below the max a sum term may lie and still matter: n terms each below exp(-cut) times
// the largest add up to at most `tol` times the exact sum (which is at least the largest term).
inline double sum_cutoff(std::size_t n_terms, double tol) {
  if (!(tol > 0.0)) return INFINITY;
  return std::log(double(n_terms) / tol);
}

}  // namespace pgm::detail
