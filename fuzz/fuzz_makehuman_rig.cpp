// libFuzzer target: MakeHuman .mhskel rigs, read with the seeds' fixed .mhw weights (both are
// paths: the bytes go through temp files).

#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "registration/makehuman.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static fuzz_support::TempFile weights("weights.mhw");
  static const bool written = (weights.write(fuzz_support::kMakeHumanWeights), true);
  (void)written;
  static fuzz_support::TempFile file("input.mhskel");
  return fuzz_support::run_reader([&] {
    (void)registration::read_makehuman_rig(file.write(data, size), weights.path(),
                                           fuzz_support::kMakeHumanVertices);
  });
}
