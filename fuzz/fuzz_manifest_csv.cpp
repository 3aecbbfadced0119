// libFuzzer target: a batch manifest CSV (read_manifest takes a path: the bytes go through a
// temp file).

#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "registration/manifest.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static fuzz_support::TempFile file("manifest.csv");
  return fuzz_support::run_reader(
      [&] { (void)registration::read_manifest(file.write(data, size)); });
}
