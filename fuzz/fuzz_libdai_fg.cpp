// libFuzzer target: libDAI factor graphs (.fg), from memory, under a model budget that keeps
// every accepted file well inside libFuzzer's memory limit.

#include <cstddef>
#include <cstdint>
#include <sstream>

#include "fuzz_support.hpp"
#include "pgm/io/libdai_fg.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(fuzz_support::as_string(data, size));
  return fuzz_support::run_reader(
      [&] { (void)pgm::read_libdai_fg_from(in, "fuzz.fg", fuzz_support::kModelBudgetBytes); });
}
