// libFuzzer target: C3D marker files (Intel, DEC, MIPS; integer and float), parsed from
// memory as read_c3d parses the file's bytes.

#include <cstddef>
#include <cstdint>
#include <span>

#include "fuzz_support.hpp"
#include "io/c3d_format.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz_support::run_reader([&] {
    (void)registration::c3d::parse_c3d(std::span<const std::uint8_t>(data, size), "fuzz.c3d");
  });
}
