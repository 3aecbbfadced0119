// libFuzzer target: UAI evidence files in all three dialects, for a fixed small model (the one
// the seeds are written for), from memory.

#include <cstddef>
#include <cstdint>
#include <sstream>

#include "fuzz_support.hpp"
#include "pgm/io/uai.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const pgm::FactorGraph graph = fuzz_support::evidence_model();
  std::istringstream in(fuzz_support::as_string(data, size));
  return fuzz_support::run_reader(
      [&] { (void)pgm::read_uai_evidence_from(in, "fuzz.evid", graph); });
}
