#pragma once
// Small helpers on file names shared by the readers.

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <string>

namespace registration::detail {

// The extension with its dot, in lower case (".c3d" for "TRIAL.C3D").
inline std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace registration::detail
