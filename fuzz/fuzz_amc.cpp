// libFuzzer target: Acclaim AMC motions of the generated demo skeleton (the seeds' skeleton;
// read_amc takes a path: the bytes go through a temp file).

#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "registration/skeleton.hpp"
#include "registration/synth.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const registration::Skeleton skeleton =
      registration::synth::make_body({1.75, fuzz_support::kSeedBodyVertices}).skeleton;
  static fuzz_support::TempFile file("input.amc");
  return fuzz_support::run_reader(
      [&] { (void)registration::read_amc(file.write(data, size), skeleton); });
}
