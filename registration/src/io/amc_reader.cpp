// Acclaim motion files (.amc): a header of ':' keywords, then per frame its number and one
// `bone value...` line per moving bone, values in the order of the bone's ASF dofs.

#include <algorithm>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>

#include "io/acclaim_text.hpp"
#include "pgm/error.hpp"
#include "registration/skeleton.hpp"
#include "skeleton/skeleton_checks.hpp"

namespace registration {

Motion read_amc(const std::filesystem::path& path, const Skeleton& skeleton) {
  check_skeleton(skeleton, "read_amc");
  const acclaim::TextFile file(path);
  std::unordered_map<std::string_view, std::size_t> index;
  std::vector<std::string> value_of;  // per bone, how an error names its values
  for (std::size_t b = 0; b < skeleton.bones.size(); ++b) {
    index.emplace(skeleton.bones[b].name, b);
    value_of.push_back("value of bone '" + skeleton.bones[b].name + "'");
  }

  Motion motion;
  bool radians = false;
  long long last_number = 0;
  std::vector<std::size_t> seen_at;  // per bone, the line that set it in this frame (0: none)
  for (const acclaim::Line& line : file.lines()) {
    const std::string_view first = line.tokens[0];
    if (first[0] == ':') {
      // :FULLY-SPECIFIED and other header keywords need nothing; only the angle unit matters.
      if (!motion.frames.empty())
        file.fail(line, "keyword " + acclaim::quoted(first) + " after the first frame");
      if (acclaim::iequals(first, ":radians")) radians = true;
      if (acclaim::iequals(first, ":degrees")) radians = false;
      continue;
    }
    if (line.tokens.size() == 1) {
      if (const std::optional<long long> number = acclaim::parse_integer(first)) {
        if (!motion.frames.empty() &&
            (last_number == std::numeric_limits<long long>::max() || *number != last_number + 1))
          file.fail(line, "frame " + std::to_string(*number) + " does not follow frame " +
                              std::to_string(last_number));
        // Every frame lists its bones; an empty one would let a file of bare numbers allocate
        // a whole frame per line.
        if (!motion.frames.empty() &&
            std::all_of(seen_at.begin(), seen_at.end(), [](std::size_t at) { return at == 0; }))
          file.fail(line, "frame " + std::to_string(last_number) + " has no bone lines");
        last_number = *number;
        MotionFrame frame(skeleton.bones.size());
        for (std::size_t b = 0; b < frame.size(); ++b)
          frame[b].assign(bone_dofs(skeleton, b).size(), 0.0);
        motion.frames.push_back(std::move(frame));
        seen_at.assign(skeleton.bones.size(), 0);
        continue;
      }
    }
    if (motion.frames.empty())
      file.fail(line, "bone line " + acclaim::quoted(first) + " before the first frame number");
    const auto found = index.find(first);
    if (found == index.end())
      file.fail(line, "bone " + acclaim::quoted(first) + " is not in the skeleton");
    const std::size_t b = found->second;
    if (seen_at[b])
      file.fail(line, "bone '" + skeleton.bones[b].name + "' appears twice in frame " +
                          std::to_string(last_number) + " (first on line " +
                          std::to_string(seen_at[b]) + ")");
    seen_at[b] = line.number;
    const std::vector<Dof>& dofs = bone_dofs(skeleton, b);
    if (line.tokens.size() - 1 != dofs.size())
      file.fail(line, "bone '" + skeleton.bones[b].name + "' has " + std::to_string(dofs.size()) +
                          " dofs but " + std::to_string(line.tokens.size() - 1) + " values");
    std::vector<double>& values = motion.frames.back()[b];
    for (std::size_t k = 0; k < dofs.size(); ++k) {
      values[k] = file.number(line, line.tokens[k + 1], value_of[b]);
      const bool rotation = dofs[k] == Dof::RX || dofs[k] == Dof::RY || dofs[k] == Dof::RZ;
      if (radians && rotation) values[k] *= 180.0 / std::numbers::pi;  // frames hold degrees
    }
  }
  return motion;
}

}  // namespace registration
