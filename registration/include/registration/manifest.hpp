#pragma once
// A batch manifest (`mocapreg batch`): a CSV whose header names the columns trial, mesh, priors
// and optionally frames (a --frames range), mesh_group (space-separated) and mesh_units; one row
// per trial. Fields may be double-quoted ("" for a quote inside).

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace registration {

struct ManifestRow {
  std::size_t line = 0;  // in the manifest, 1-based
  // Paths resolved against the manifest's folder; an empty priors: proposed from the mesh.
  std::string trial, mesh, priors, frames, mesh_units;
  std::vector<std::string> mesh_groups;
  std::string result_name;  // the trial's path as written, '/' as '_', extension .json
};

// Throws pgm::ParseError naming the file and line for a missing or unknown column, a row with
// another number of fields than the header, a row without a trial or mesh, an unclosed quote, or
// a trial listed twice (its results would collide).
std::vector<ManifestRow> read_manifest(const std::filesystem::path& path);

}  // namespace registration
