// libFuzzer target: MakeHuman .mhw skin weights, read with the seeds' fixed .mhskel rig (both
// are paths: the bytes go through temp files).

#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "registration/makehuman.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static fuzz_support::TempFile rig("rig.mhskel");
  static const bool written = (rig.write(fuzz_support::kMakeHumanRig), true);
  (void)written;
  static fuzz_support::TempFile file("input.mhw");
  return fuzz_support::run_reader([&] {
    (void)registration::read_makehuman_rig(rig.path(), file.write(data, size),
                                           fuzz_support::kMakeHumanVertices);
  });
}
