#pragma once
// Pairwise potentials: log psi(i, j) between state i of a first variable and state j of a second.
//
// A potential is an interface so that large state spaces need no table: a potential computed on
// the fly (from points, distances, ...) plugs into tree BP, loopy BP and max-product alike. The
// hot path of message passing is PairwisePotential::message, which a potential may override with
// a kernel that exploits its structure; the reference kernel below is the oracle they must match.

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "pgm/factor.hpp"
#include "pgm/semiring.hpp"

namespace pgm {

// Which way a message crosses a potential: from its first (row) variable to its second (column)
// variable, or back.
enum class Direction { RowToCol, ColToRow };

// The message kernels the engine knows. `Auto` lets the potential pick by its type and size.
enum class MessageKernel { Auto, Reference, DenseTable, DenseSimd, Spatial, Separable };
const char* to_string(MessageKernel kernel);
MessageKernel message_kernel_from_string(const std::string& name);  // throws Error when unknown

struct MessageOptions {
  MessageKernel kernel = MessageKernel::Auto;
  // Sum-product kernels that skip work may drop contributions whose total is below this fraction
  // of the message entry they belong to. Max-product kernels are always exact.
  double sum_tolerance = 1e-6;
  // Sum-product kernels that skip work may also drop, from each entry t, terms whose total
  // weighted by exp(target_weights[t]) is below this fraction of the largest weighted entry
  // (0: off). The receiver's other factors make good weights: what it multiplies the entry by.
  double sum_absolute_tolerance = 0.0;
  // Log weights, one per target state, or empty (all 0). A target of weight -inf is not needed:
  // kernels may leave it at -inf.
  std::span<const double> target_weights;
};

class PairwisePotential {
 public:
  virtual ~PairwisePotential() = default;

  virtual int rows() const = 0;  // states of the first variable
  virtual int cols() const = 0;  // states of the second variable
  virtual double log_psi(int i, int j) const = 0;
  virtual std::string name() const = 0;
  // An upper bound on log_psi over every pair, for pruning; +inf (the default) means unknown.
  virtual double max_log_psi() const;

  // out[t] = (+) over source states s of in[s] + log psi, for every target state t, where (+) is
  // log-sum-exp (Sum) or max (Max). The output is not normalised. Entries of `in` that are -inf
  // (ruled out, e.g. by evidence) must cost nothing. Must be safe to call from several threads.
  // Returns the kernel that ran. The default runs the reference kernel.
  virtual MessageKernel message(Direction dir, Semiring semiring, std::span<const double> in,
                                std::span<double> out, const MessageOptions& options) const;
};

// The reference kernel: evaluates log_psi for every pair of live states. Slow and obviously right.
void reference_message(const PairwisePotential& psi, Direction dir, Semiring semiring,
                       std::span<const double> in, std::span<double> out);

// A stored dense table, row-major (rows() x cols() log values).
class TablePotential final : public PairwisePotential {
 public:
  // Throws ModelError on a size mismatch, MemoryBudgetError over the budget.
  TablePotential(int rows, int cols, std::vector<double> log_values,
                 std::size_t budget_bytes = kDefaultTableBudgetBytes);
  // From a two-variable factor; `first` names the variable that indexes rows.
  TablePotential(const TableFactor& factor, int first);

  int rows() const override { return rows_; }
  int cols() const override { return cols_; }
  double log_psi(int i, int j) const override {
    return log_[static_cast<std::size_t>(i) * static_cast<std::size_t>(cols_) +
                static_cast<std::size_t>(j)];
  }
  std::string name() const override { return "table"; }
  double max_log_psi() const override { return max_; }  // the largest entry
  MessageKernel message(Direction dir, Semiring semiring, std::span<const double> in,
                        std::span<double> out, const MessageOptions& options) const override;
  std::span<const double> log_values() const { return log_; }

 private:
  int rows_, cols_;
  std::vector<double> log_;
  double max_ = 0.0;
};

}  // namespace pgm
