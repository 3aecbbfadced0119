#pragma once
// Where P(child | parents) sits in a TableFactor (row-major over its scope sorted by id): the
// child's states of one parent state step by `child_stride` from a base offset.

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "pgm/factor.hpp"

namespace pgm::detail {

struct CptLayout {
  CptLayout(const TableFactor& table, int child) : size(table.size()) {
    const auto& scope = table.scope();
    std::size_t stride = 1;
    for (std::size_t j = scope.size(); j-- > 0;) {
      if (scope[j].id == child) {
        child_stride = stride;
        child_card = scope[j].card;
      } else {
        parents.push_back(scope[j]);
        parent_stride.push_back(stride);
      }
      stride *= std::size_t(scope[j].card);
    }
  }

  // Calls f(base) once per joint state of the parents, with the offset of the child's state 0.
  template <class F>
  void for_each_row(F f) const {
    for (std::size_t i = 0; i < size; ++i)
      if ((i / child_stride) % std::size_t(child_card) == 0) f(i);
  }
  // The base offset for the parents' states in a full assignment (indexed by variable id).
  std::size_t base_of(std::span<const int> assignment) const {
    std::size_t base = 0;
    for (std::size_t p = 0; p < parents.size(); ++p)
      base += std::size_t(assignment[std::size_t(parents[p].id)]) * parent_stride[p];
    return base;
  }
  // "(x3 = 1, x5 = 0)" for the parent states at `base`; "()" without parents.
  std::string parents_text(std::size_t base) const {
    std::string s = "(";
    for (std::size_t p = parents.size(); p-- > 0;) {
      s += "x" + std::to_string(parents[p].id) + " = " +
           std::to_string(base / parent_stride[p] % std::size_t(parents[p].card));
      if (p) s += ", ";
    }
    return s + ")";
  }

  std::size_t size = 0;
  std::size_t child_stride = 1;
  int child_card = 1;
  std::vector<Var> parents;  // descending id
  std::vector<std::size_t> parent_stride;
};

}  // namespace pgm::detail
