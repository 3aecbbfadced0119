// libFuzzer target: CSV marker files (read_marker_csv takes a path: the bytes go through a
// temp file).

#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "registration/markers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static fuzz_support::TempFile file("input.csv");
  return fuzz_support::run_reader(
      [&] { (void)registration::read_marker_csv(file.write(data, size)); });
}
