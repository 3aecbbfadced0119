// libFuzzer target: TRC marker files (read_trc takes a path: the bytes go through a temp file).

#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "registration/markers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static fuzz_support::TempFile file("input.trc");
  return fuzz_support::run_reader([&] { (void)registration::read_trc(file.write(data, size)); });
}
