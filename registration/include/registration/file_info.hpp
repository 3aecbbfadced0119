#pragma once
// A short human-readable summary of an input file, for `mocapreg info FILE`.

#include <filesystem>
#include <string>

namespace registration {

// Reads `path` with the project's readers, chosen by extension (any case), and returns a
// multi-line summary ending in a line end:
//  - .c3d .trc .csv (markers): frames, rate, first frame, units, number of markers, then per
//    marker its label and missing samples, and which of the 41 CMU markers are absent;
//  - .asf (skeleton): bones with parent, length and dofs, units (metres per unit), root order;
//  - .amc (motion): frames and bones; reading one needs its skeleton, `asf_path`: without it the
//    summary only says so;
//  - anything else is read as a mesh (read_mesh: OBJ, PLY, assimp's formats): vertices, faces,
//    groups with their face counts, the file unit chosen, height and bounding box in metres.
// Throws the readers' pgm::Error (pgm::ParseError naming the file) on unreadable or malformed
// input, and pgm::Error when `asf_path` is given for a file that is not an AMC.
std::string describe_file(const std::filesystem::path& path,
                          const std::filesystem::path& asf_path = {});

}  // namespace registration
