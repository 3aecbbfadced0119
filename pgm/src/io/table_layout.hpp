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

// Calls f(i, offset) for each of the `states` entries of a table over `scope` in the file's
// order (the last scope variable fastest, as UAI lists them), with the entry's offset in the
// engine's layout: an odometer over the file's order.
template <class F>
void for_each_in_uai_order(std::span<const Var> scope, std::size_t states, F f) {
  const auto stride = engine_strides(scope);
  std::vector<int> digit(scope.size(), 0);
  std::size_t own = 0;
  for (std::size_t i = 0; i < states; ++i) {
    f(i, own);
    for (std::size_t k = scope.size(); k-- > 0;) {
      if (++digit[k] < scope[k].card) {
        own += stride[k];
        break;
      }
      own -= stride[k] * static_cast<std::size_t>(scope[k].card - 1);
      digit[k] = 0;
    }
  }
}

}  // namespace pgm::io_detail
