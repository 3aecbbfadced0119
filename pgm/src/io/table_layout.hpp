#pragma once
// Where a file's table entries go in the engine's own layout (row-major over the sorted scope),
// so that a reader can write each value straight into the factor's table: one table in memory
// per factor while reading, never a file-order copy beside it.

#include <cstddef>
#include <span>
#include <vector>

#include "pgm/variable.hpp"

namespace pgm::io_detail {

// For each variable of `scope` in the file's order, its stride in the engine's layout: the entry
// with states (s_0, ..., s_k-1) is at sum s_j * stride[j]. The scope lists each variable once.
inline std::vector<std::size_t> engine_strides(std::span<const Var> scope) {
  std::vector<std::size_t> stride(scope.size(), 1);
  for (std::size_t p = 0; p < scope.size(); ++p)
    for (const Var& other : scope)
      if (other.id > scope[p].id) stride[p] *= static_cast<std::size_t>(other.card);
  return stride;
}

}  // namespace pgm::io_detail
