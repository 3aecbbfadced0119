// libFuzzer target: UAI result files (PR, MAR, MAP; 2014 and 2010 layouts), from memory.

#include <cstddef>
#include <cstdint>
#include <sstream>

#include "fuzz_support.hpp"
#include "pgm/io/uai.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(fuzz_support::as_string(data, size));
  return fuzz_support::run_reader([&] { (void)pgm::read_uai_result_from(in, "fuzz.uai.MAR"); });
}
