#pragma once
// Dense factors over a set of discrete variables, stored as natural-log values.
//
// The table is row-major over the sorted scope: the variable with the largest id changes fastest.
// Zero probabilities are -infinity. Every operation works in log space, so products of thousands
// of factors neither underflow nor overflow.

#include <cstddef>
#include <span>
#include <vector>

#include "pgm/semiring.hpp"
#include "pgm/variable.hpp"

namespace pgm {

// Dense tables larger than this are refused unless a caller passes a larger budget: at 24,000
// states a pairwise table is 4.6 GB of doubles, which is what computed potentials are for.
inline constexpr std::size_t kDefaultTableBudgetBytes = std::size_t{2} << 30;

// What the model readers (UAI, libDAI .fg) allow all of a file's dense tables together, unless a
// caller passes another budget. It equals the junction tree's default clique budget, and
// pgm-infer passes its --max-clique-mib to both.
inline constexpr std::size_t kDefaultModelBudgetBytes = std::size_t{1} << 30;

// Bytes a dense double table over `scope` needs; throws MemoryBudgetError (naming the size and
// suggesting a computed potential) when it exceeds `budget_bytes`.
std::size_t checked_table_bytes(const VarSet& scope,
                                std::size_t budget_bytes = kDefaultTableBudgetBytes);

// How a caller's flat table is ordered relative to the scope as the caller listed it.
enum class TableOrder {
  LastFastest,   // C order: the UAI format
  FirstFastest,  // Fortran order: the libDAI .fg format
};

class TableFactor {
 public:
  // The constant factor 1 over no variables.
  TableFactor();
  // A factor over `scope` with every log value equal to `log_fill`.
  explicit TableFactor(VarSet scope, double log_fill = 0.0);
  // Log values in this class's own layout (row-major over the sorted scope).
  TableFactor(VarSet scope, std::vector<double> log_values);

  // A factor from linear (non-negative) values listed over `scope` in the caller's order, which
  // need not be sorted. Throws ModelError on a wrong length, a negative or non-finite value.
  static TableFactor from_values(std::span<const Var> scope, std::span<const double> values,
                                 TableOrder order = TableOrder::LastFastest);

  const VarSet& scope() const { return scope_; }
  std::size_t size() const { return log_.size(); }
  std::span<const double> log_values() const { return log_; }
  std::span<double> log_values() { return log_; }
  double operator[](std::size_t index) const { return log_[index]; }

  // Linear index of a joint state given per-variable states in scope order, and back.
  std::size_t index_of(std::span<const int> states) const;
  std::vector<int> states_of(std::size_t index) const;
  // Log value at the joint state that `assignment` (indexed by variable id) gives.
  double log_value_at(std::span<const int> assignment) const;

  // Factor algebra. Operands may have any scopes; the result is over their union.
  TableFactor operator*(const TableFactor& other) const;
  TableFactor& operator*=(const TableFactor& other);
  // Division with 0/0 = 0 (as in Hugin propagation).
  TableFactor operator/(const TableFactor& other) const;

  // Sum (log-sum-exp) or maximise away the given variables, or keep only `keep`.
  TableFactor sum_out(const VarSet& vars) const;
  TableFactor max_out(const VarSet& vars) const;
  TableFactor marginal(const VarSet& keep, Semiring semiring = Semiring::Sum) const;

  // Condition on variable `id` taking `state`: the result no longer contains the variable.
  TableFactor reduce(int id, int state) const;

  double log_sum() const;          // log of the sum of all entries; -inf for an all-zero table
  double log_max() const;          // log of the largest entry
  std::size_t argmax() const;      // first index of the largest entry
  TableFactor normalised() const;  // entries sum to 1; throws ModelError for an all-zero table
  double entropy() const;          // entropy in nats of the normalised distribution

 private:
  TableFactor reduce_over(const VarSet& vars, Semiring semiring) const;

  VarSet scope_;
  std::vector<double> log_;
};

}  // namespace pgm
