// Writes skeletons and motion as Acclaim ASF/AMC text that read_asf/read_amc read back: numbers
// in their shortest exact form, so a round trip changes nothing but the rounding of units.

#include <cctype>
#include <cmath>
#include <numbers>
#include <ostream>
#include <string>
#include <vector>

#include "io/acclaim_text.hpp"
#include "pgm/error.hpp"
#include "pgm/io/atomic_file.hpp"
#include "registration/skeleton.hpp"
#include "skeleton/axis_rotation.hpp"
#include "skeleton/skeleton_checks.hpp"

namespace registration {

namespace {

using acclaim::format_number;

[[noreturn]] void fail(std::string_view who, const std::string& what) {
  throw pgm::Error(std::string(who) + ": " + what);
}

// A bone name must survive as one token of both files: printable, no blanks or comment marks,
// not read as a keyword (':'), a limit ('(') or an AMC frame number.
void check_bone_name(const std::string& name, std::string_view who) {
  bool printable = !name.empty();
  for (char c : name) printable = printable && c > 0x20 && c < 0x7f && c != '#';
  if (!printable || name[0] == ':' || name[0] == '(' || acclaim::parse_integer(name))
    fail(who, "bone name " + acclaim::quoted(name) + " cannot be written as an Acclaim token");
}

void check_skeleton_name(const std::string& name, std::string_view who) {
  bool ok = true;
  for (char c : name) ok = ok && c >= 0x20 && c < 0x7f && c != '#';
  if (!ok || (!name.empty() && (name.front() == ' ' || name.back() == ' ')))
    fail(who, "skeleton name " + acclaim::quoted(name) +
                  " must be printable, without '#' or blanks at its ends");
}

std::string vector_text(const Eigen::Vector3d& v) {
  return format_number(v.x()) + " " + format_number(v.y()) + " " + format_number(v.z());
}

std::string degrees_text(const Eigen::Matrix3d& axis) {
  return vector_text(xyz_euler_angles(axis) * (180.0 / std::numbers::pi));
}

std::string dof_list(const std::vector<Dof>& dofs, bool upper) {
  std::string out;
  for (Dof dof : dofs) {
    std::string token(acclaim::dof_token(dof));
    if (upper)
      for (char& c : token) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    out += " " + token;
  }
  return out;
}

}  // namespace

void write_asf(const std::filesystem::path& path, const Skeleton& skeleton) {
  constexpr std::string_view who = "write_asf";
  check_skeleton(skeleton, who);
  check_skeleton_name(skeleton.name, who);
  for (std::size_t b = 1; b < skeleton.bones.size(); ++b)
    check_bone_name(skeleton.bones[b].name, who);
  const double unit = skeleton.metres_per_unit;

  std::string text = "# Acclaim skeleton written by pgmreg\n:version 1.10\n";
  if (!skeleton.name.empty()) text += ":name " + skeleton.name + "\n";
  // `length L` means units of 1/L inch, the CMU reading that read_asf applies.
  text += ":units\n  mass 1.0\n  length " + format_number(0.0254 / unit) + "\n  angle deg\n";
  text += ":root\n  order" + dof_list(skeleton.root_order, true) + "\n  axis XYZ\n";
  text += "  position " + vector_text(skeleton.root_position / unit) + "\n";
  text += "  orientation " + degrees_text(skeleton.root_axis) + "\n";
  text += ":bonedata\n";
  for (std::size_t b = 1; b < skeleton.bones.size(); ++b) {
    const Bone& bone = skeleton.bones[b];
    text += "  begin\n    id " + std::to_string(b) + "\n    name " + bone.name + "\n";
    text += "    direction " + vector_text(bone.direction) + "\n";
    text += "    length " + format_number(bone.length / unit) + "\n";
    text += "    axis " + degrees_text(bone.axis) + " XYZ\n";
    if (!bone.dofs.empty()) text += "    dof" + dof_list(bone.dofs, false) + "\n";
    text += "  end\n";
  }
  text += ":hierarchy\n  begin\n";
  std::vector<std::vector<std::size_t>> children(skeleton.bones.size());
  for (std::size_t b = 1; b < skeleton.bones.size(); ++b)
    children[static_cast<std::size_t>(skeleton.bones[b].parent)].push_back(b);
  for (std::size_t b = 0; b < skeleton.bones.size(); ++b) {
    if (children[b].empty()) continue;
    text += "    " + skeleton.bones[b].name;
    for (std::size_t child : children[b]) text += " " + skeleton.bones[child].name;
    text += "\n";
  }
  text += "  end\n";
  pgm::write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

void write_amc(const std::filesystem::path& path, const Skeleton& skeleton, const Motion& motion) {
  constexpr std::string_view who = "write_amc";
  check_skeleton(skeleton, who);
  for (std::size_t b = 1; b < skeleton.bones.size(); ++b)
    check_bone_name(skeleton.bones[b].name, who);
  for (std::size_t f = 0; f < motion.frames.size(); ++f) {
    check_frame(skeleton, motion.frames[f], who);
    for (const std::vector<double>& values : motion.frames[f])
      for (double v : values)
        if (!std::isfinite(v))
          fail(who, "frame " + std::to_string(f) + " has a value that is not finite");
  }

  pgm::write_file_atomically(path, [&](std::ostream& out) {
    out << "# Acclaim motion written by pgmreg\n:FULLY-SPECIFIED\n:DEGREES\n";
    std::string text;
    for (std::size_t f = 0; f < motion.frames.size(); ++f) {
      const MotionFrame& frame = motion.frames[f];
      text = std::to_string(f + 1);  // frames count from 1, as CMU's do
      text += '\n';
      for (std::size_t b = 0; b < frame.size(); ++b) {
        const std::size_t count = bone_dofs(skeleton, b).size();
        if (count == 0) continue;  // a bone without dofs has no line
        text += skeleton.bones[b].name;
        for (std::size_t k = 0; k < count; ++k) {
          text += ' ';
          text += format_number(frame[b].empty() ? 0.0 : frame[b][k]);
        }
        text += "\n";
      }
      out << text;
    }
  });
}

}  // namespace registration
