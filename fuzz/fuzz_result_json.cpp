// libFuzzer target: RESULT.json as mocapreg evaluate reads it back (read_result takes a path:
// the bytes go through a temp file).

#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "registration/result_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static fuzz_support::TempFile file("input.json");
  return fuzz_support::run_reader([&] { (void)registration::read_result(file.write(data, size)); });
}
