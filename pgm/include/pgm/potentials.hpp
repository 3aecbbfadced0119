#pragma once
// Pairwise potentials computed on the fly, for state spaces too large for a table (one state per
// mesh vertex: 24,000 states make a 4.6 GB double table), with fast exact message kernels.
//
// Kernels (MessageOptions::kernel; Auto picks by type and size, the return value says what ran):
//   reference   every potential: the oracle of pairwise.hpp.
//   dense_simd  DistancePotential: every live pair, in float with an exact double re-check.
//   spatial     DistancePotential: k-d box tree over the source points, exact pruning.
//   separable   SeparablePotential: lower envelope of parabolas, O(N log N).
// An explicit request a potential does not support throws UnsupportedError.
//
// Guarantees (the reference kernel is the oracle):
//   Max-product: exact. Every kernel's value is a double evaluation of in[s] + log_psi(s, t) with
//     the expression log_psi uses, maximised over a set of sources proven to contain every
//     maximiser (dense_simd: a float pass with a rigorous rounding bound, then a double re-check;
//     spatial: box bounds; separable: the envelope), so it equals the reference up to rounding.
//   Sum-product: with tol = options.sum_tolerance (>= 0), the kernels drop only terms whose total
//     is at most tol times the exact sum (plus terms below exp(-700) of the largest), so
//         out_exact + log(1 - tol) <= out <= out_exact      up to rounding (~1e-13 relative),
//     an absolute error of at most ~tol in log space. tol = 0 keeps every term.
//     The spatial kernel also takes options.sum_absolute_tolerance = abs > 0 with the log weights
//     w = options.target_weights (all 0 when empty): then, in linear terms,
//         exp(w_t) (exact_t - out_t) <= tol exp(w_t) exact_t + abs max_t' exp(w_t') exact_t',
//     and out_t <= exact_t: a target whose weighted value is far below the largest costs little
//     or nothing (its max term, or -inf where its weight is -inf). The largest weighted entry is
//     bounded from below by a few targets' exact max terms, so the floor is never too high.
// Sources with in[s] = -inf cost nothing; with at most 16 live sources (hard evidence) every
// kernel costs O(live x targets). Each target is computed by one thread in a fixed order, so
// results do not depend on the number of OpenMP threads. Scratch per call is O(states).

#include <array>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "pgm/pairwise.hpp"

namespace pgm {

namespace detail {
struct PointTree;
}

// log psi as a function of a distance r: -(a - r)^2 / (2 delta^2), the seed paper's eq. 2 without
// its constant normaliser (it cancels in every normalised message). Maximal at r = a.
struct GaussianProfile {
  double a = 0.0;      // the preferred distance
  double delta = 1.0;  // the width; must be positive

  double operator()(double r) const {
    const double s = a - r;
    return -(s * s) / (2.0 * delta * delta);
  }
};

// Any callable log psi(i, j); messages use the reference kernel ("function").
class FunctionPotential final : public PairwisePotential {
 public:
  // Throws ModelError when a size is below one or the function is empty.
  FunctionPotential(int rows, int cols, std::function<double(int, int)> log_psi);

  int rows() const override { return rows_; }
  int cols() const override { return cols_; }
  double log_psi(int i, int j) const override { return fn_(i, j); }
  std::string name() const override { return "function"; }
  MessageKernel message(Direction dir, Semiring semiring, std::span<const double> in,
                        std::span<double> out, const MessageOptions& options) const override;

 private:
  int rows_, cols_;
  std::function<double(int, int)> fn_;
};

// log psi(i, j) = profile(|p_i - q_j|) for points p_i (rows) and q_j (columns) in R^3; points of
// lower dimension leave the unused coordinates at zero.
class DistancePotential final : public PairwisePotential {
 public:
  using Point = std::array<double, 3>;
  // Throws ModelError on an empty point set, a non-finite coordinate or a bad profile.
  DistancePotential(std::vector<Point> row_points, std::vector<Point> col_points,
                    GaussianProfile profile);
  ~DistancePotential() override;

  int rows() const override;
  int cols() const override;
  double log_psi(int i, int j) const override;
  std::string name() const override { return "distance"; }
  double max_log_psi() const override { return 0.0; }  // the profile's peak
  const GaussianProfile& profile() const { return profile_; }

  // Auto: spatial from kSpatialMinStates source states on, dense_simd below.
  static constexpr int kSpatialMinStates = 300;
  MessageKernel message(Direction dir, Semiring semiring, std::span<const double> in,
                        std::span<double> out, const MessageOptions& options) const override;
  // Max-product message that also gives, per target, a source state reaching out[t] (-1 where
  // out[t] is -inf). Throws UnsupportedError for a kernel other than auto, dense_simd, spatial.
  MessageKernel max_message_with_argmax(Direction dir, std::span<const double> in,
                                        std::span<double> out, std::span<int> argmax,
                                        const MessageOptions& options) const;

 private:
  GaussianProfile profile_;
  // Both point sets, centred on a common origin, each sorted into its own box tree.
  std::unique_ptr<const detail::PointTree> rows_, cols_;
};

// log psi(i, j) = profile(g_i + h_j) for per-state scalars g (rows) and h (columns): a path
// length through a fixed junction, as the geodesic between two body parts in the seed paper.
class SeparablePotential final : public PairwisePotential {
 public:
  // Throws ModelError on an empty vector, a non-finite value or a bad profile.
  SeparablePotential(std::vector<double> g, std::vector<double> h, GaussianProfile profile);

  int rows() const override { return static_cast<int>(g_.size()); }
  int cols() const override { return static_cast<int>(h_.size()); }
  double log_psi(int i, int j) const override {
    return profile_(g_[static_cast<std::size_t>(i)] + h_[static_cast<std::size_t>(j)]);
  }
  std::string name() const override { return "separable"; }
  double max_log_psi() const override { return 0.0; }  // the profile's peak

  MessageKernel message(Direction dir, Semiring semiring, std::span<const double> in,
                        std::span<double> out, const MessageOptions& options) const override;
  // As DistancePotential::max_message_with_argmax; kernels auto and separable.
  MessageKernel max_message_with_argmax(Direction dir, std::span<const double> in,
                                        std::span<double> out, std::span<int> argmax,
                                        const MessageOptions& options) const;

 private:
  GaussianProfile profile_;
  std::vector<double> g_, h_;
  std::vector<int> g_order_, h_order_;  // states sorted by their scalar, built once
};

}  // namespace pgm
