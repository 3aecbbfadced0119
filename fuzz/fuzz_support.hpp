#pragma once
// What the fuzz targets share. A target feeds libFuzzer's bytes to one reader; a pgm::Error (or
// any exception derived from it) is the reader rightly refusing the input, and anything else
// escapes to libFuzzer as a finding: another exception type (std::terminate), a crash, a
// sanitizer report, a leak, a timeout or running out of memory.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "pgm/error.hpp"
#include "pgm/graph.hpp"

namespace fuzz_support {

// Readers that take only a path get the bytes through one file per process, written anew for
// every input and removed at exit. It lives in $TMPDIR, else /dev/shm (memory) where there is
// one, else /tmp, and keeps the extension the reader dispatches on.
class TempFile {
 public:
  explicit TempFile(const std::string& name)
      : path_(directory() / ("pgmreg-fuzz-" + std::to_string(::getpid()) + "-" + name)) {}
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  ~TempFile() {
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
  }

  const std::filesystem::path& write(const std::uint8_t* data, std::size_t size) {
    // A new file each time: ext4 flushes a file truncated and rewritten in place when it is
    // closed, which makes every input cost a disk write.
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
    std::ofstream out(path_, std::ios::binary);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    return path_;
  }
  const std::filesystem::path& write(const std::string& text) {
    return write(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  static std::filesystem::path directory() {
    if (const char* tmpdir = std::getenv("TMPDIR"); tmpdir && *tmpdir) return tmpdir;
    std::error_code ignored;
    if (std::filesystem::is_directory("/dev/shm", ignored)) return "/dev/shm";
    return std::filesystem::temp_directory_path();
  }

  std::filesystem::path path_;
};

// One read of one input. A pgm::Error is the reader rightly refusing it; anything else escapes to
// libFuzzer as a finding. Returns 0, what LLVMFuzzerTestOneInput returns.
template <class Read>
int run_reader(Read&& read) {
  try {
    read();
  } catch (const pgm::Error&) {
  }
  return 0;
}

inline std::string as_string(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// The model the evidence target reads evidence for, and the seeds are written for: four
// variables with 2, 3, 2 and 5 states in a chain.
inline pgm::FactorGraph evidence_model() {
  pgm::FactorGraph graph;
  for (int card : {2, 3, 2, 5}) graph.add_variable(card);
  for (int v = 0; v + 1 < 4; ++v)
    graph.add_factor(pgm::TableFactor(pgm::VarSet{graph.var(v), graph.var(v + 1)}, 0.0));
  return graph;
}

// Budget for the model targets: well under libFuzzer's 2 GB memory limit, so that a file the
// readers accept never counts as running out of memory, while every budget check is reachable.
inline constexpr std::size_t kModelBudgetBytes = std::size_t{64} << 20;

// The generated demo body the seeds are made from, at the generator's smallest size: its
// skeleton is the one the AMC target reads motions for.
inline constexpr int kSeedBodyVertices = 1000;

// The project writes no MakeHuman files, so the rig seeds are these small ones (as in
// tests/registration/makehuman_test.cpp): two bones, the child listed first, joints as vertex
// lists, skin weights per bone; each rig target reads one of them as the fixed companion file.
inline constexpr int kMakeHumanVertices = 1000;
inline constexpr const char* kMakeHumanRig = R"({"bones": {
  "arm": {"head": "arm_h", "tail": "arm_t", "parent": "root"},
  "root": {"head": "root_h", "tail": "arm_h", "parent": null}},
  "joints": {"root_h": [0], "arm_h": [1, 2], "arm_t": [3]}}
)";
inline constexpr const char* kMakeHumanWeights =
    R"({"weights": {"root": [[0, 1.0], [1, 1], [2, 1], [4, 0.5]], "arm": [[3, 2.0], [4, 0.5]]}}
)";

}  // namespace fuzz_support
