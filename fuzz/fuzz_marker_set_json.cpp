// libFuzzer target: marker-set JSON (MarkerSet::from_json, in memory).

#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "registration/marker_set.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz_support::run_reader([&] {
    (void)registration::MarkerSet::from_json(fuzz_support::as_string(data, size), "fuzz.json");
  });
}
