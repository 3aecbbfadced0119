// libFuzzer target: the assimp-based mesh reader, through read_mesh on an STL file (ASCII and
// binary). read_mesh dispatches on the extension and takes a path: the bytes go through a temp
// file. Lengths are taken as metres, so no input is refused for its height alone.

#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "registration/mesh.hpp"

// Finding (issue 14): assimp 5.2's STL importer leaks an aiMesh and an aiNode (2.4 KB) on some
// malformed ASCII STL files, inside libassimp, which this project cannot fix: LeakSanitizer is
// told to ignore leaks allocated from libassimp, so that the target still finds everything else
// (crashes, memory errors, other exceptions, our own leaks).
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libassimp.so\n";
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static fuzz_support::TempFile file("input.stl");
  return fuzz_support::run_reader([&] {
    (void)registration::read_mesh(file.write(data, size), {registration::LengthUnit::Metre});
  });
}
