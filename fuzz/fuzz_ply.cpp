// libFuzzer target: PLY meshes (ASCII, binary little and big endian) through read_mesh (the
// project's own reader). read_mesh dispatches on the extension and takes a path: the bytes go
// through a temp file. Lengths are taken as metres, so no input is refused for its height alone.

#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "registration/mesh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static fuzz_support::TempFile file("input.ply");
  return fuzz_support::run_reader([&] {
    (void)registration::read_mesh(file.write(data, size), {registration::LengthUnit::Metre});
  });
}
