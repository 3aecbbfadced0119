// libFuzzer target: MakeHuman .target shape targets (a path: the bytes go through a temp file).

#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "registration/makehuman.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static fuzz_support::TempFile file("input.target");
  return fuzz_support::run_reader([&] {
    (void)registration::read_makehuman_target(file.write(data, size),
                                              fuzz_support::kMakeHumanVertices, 0.1);
  });
}
