#include "registration/markers.hpp"
#include "io/path_util.hpp"

#include <algorithm>
#include <cctype>
#include <string>

#include "pgm/error.hpp"

namespace registration {

namespace {

// C3D pads labels with spaces (some writers with NULs); text exports may carry tabs or CRs.
bool is_padding(char c) {
  return c == ' ' || c == '\t' || c == '\0' || c == '\r' || c == '\n';
}

int index_of(const std::vector<std::string>& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

}  // namespace

std::string marker_name(const std::string& label) {
  const std::size_t colon = label.rfind(':');
  std::size_t begin = colon == std::string::npos ? 0 : colon + 1;
  std::size_t end = label.size();
  while (begin < end && is_padding(label[begin])) ++begin;
  while (end > begin && is_padding(label[end - 1])) --end;
  return label.substr(begin, end - begin);
}

int MarkerFrame::find(const std::string& name) const {
  return index_of(names, name);
}

int MarkerTrial::find(const std::string& name) const {
  return index_of(names, name);
}

MarkerFrame MarkerTrial::frame(std::size_t index) const {
  if (index >= frames.size() || index >= valid.size())
    throw pgm::Error("marker trial: frame " + std::to_string(index) + " requested, the trial has " +
                     std::to_string(frames.size()) + " frames");
  return MarkerFrame{names, frames[index], valid[index]};
}

MarkerTrial read_markers(const std::filesystem::path& path) {
  const std::string ext = detail::lower_extension(path);
  if (ext == ".c3d") return read_c3d(path);
  if (ext == ".trc") return read_trc(path);
  if (ext == ".csv") return read_marker_csv(path);
  throw pgm::ParseError(path.string(), 0,
                        "unknown marker file type '" + ext + "' (expected .c3d, .trc or .csv)");
}

}  // namespace registration
