// libFuzzer target: UAI model files (MARKOV, BAYES), from memory, under a model budget that
// keeps every accepted file well inside libFuzzer's memory limit.

#include <cstddef>
#include <cstdint>
#include <sstream>

#include "fuzz_support.hpp"
#include "pgm/io/uai.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(fuzz_support::as_string(data, size));
  return fuzz_support::run_reader(
      [&] { (void)pgm::read_uai_model_from(in, "fuzz.uai", fuzz_support::kModelBudgetBytes); });
}
