// libFuzzer target: Acclaim ASF skeletons (read_asf takes a path: the bytes go through a temp
// file).

#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "registration/skeleton.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static fuzz_support::TempFile file("input.asf");
  return fuzz_support::run_reader([&] { (void)registration::read_asf(file.write(data, size)); });
}
