// Acclaim skeleton files (.asf), as written by Vicon for the CMU motion-capture database.

#include <cmath>
#include <functional>
#include <numbers>
#include <optional>
#include <queue>
#include <string>
#include <unordered_map>

#include "io/acclaim_text.hpp"
#include "pgm/error.hpp"
#include "registration/skeleton.hpp"
#include "skeleton/axis_rotation.hpp"

namespace registration {

namespace {

using acclaim::AxisOrder;
using acclaim::iequals;
using acclaim::Line;

// A bone as written in the file: values stay in file units until all sections are read, since
// `:units` may in principle follow the data it scales.
struct RawBone {
  std::size_t line = 0;  // of its `begin`
  std::string name;
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();
  double length = 0.0;
  Eigen::Vector3d axis_angles = Eigen::Vector3d::Zero();
  AxisOrder axis_order{0, 1, 2};
  std::vector<Dof> dofs;
  bool has_direction = false, has_length = false, has_limits = false;
  std::size_t limits = 0;
};

struct RawRoot {
  std::vector<Dof> order;
  AxisOrder axis_order{0, 1, 2};
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d orientation = Eigen::Vector3d::Zero();
};

class AsfParser {
 public:
  explicit AsfParser(const acclaim::TextFile& file) : file_(file), lines_(file.lines()) {}

  Skeleton parse() {
    bool seen_root = false, seen_bonedata = false, seen_hierarchy = false, seen_units = false;
    while (i_ < lines_.size()) {
      const Line& line = lines_[i_++];
      const std::string_view keyword = line.tokens[0];
      if (keyword[0] != ':')
        file_.fail(line, "expected a ':' keyword, found " + acclaim::quoted(keyword));
      const auto once = [&](bool& seen) {
        if (seen) file_.fail(line, "a second " + acclaim::lowercase(keyword) + " section");
        seen = true;
      };
      if (iequals(keyword, ":name")) {
        skeleton_.name = rest_of_line(line);
      } else if (iequals(keyword, ":units")) {
        once(seen_units);
        parse_units();
      } else if (iequals(keyword, ":root")) {
        once(seen_root);
        parse_root();
      } else if (iequals(keyword, ":bonedata")) {
        once(seen_bonedata);
        parse_bonedata();
      } else if (iequals(keyword, ":hierarchy")) {
        once(seen_hierarchy);
        parse_hierarchy(line);
      } else {
        skip_section();  // :version, :documentation, and sections this program does not use
      }
    }
    // A file cut short loses its last sections: say so instead of returning a partial skeleton.
    for (auto [seen, section] :
         {std::pair{seen_root, ":root"}, std::pair{seen_bonedata, ":bonedata"},
          std::pair{seen_hierarchy, ":hierarchy"}})
      if (!seen) throw pgm::ParseError(file_.name(), 0, std::string("no ") + section + " section");
    return build();
  }

 private:
  static std::string rest_of_line(const Line& line) {
    if (line.tokens.size() < 2) return {};
    const auto offset = static_cast<std::size_t>(line.tokens[1].data() - line.text.data());
    return std::string(line.text.substr(offset));
  }

  bool at_section_end() const { return i_ >= lines_.size() || lines_[i_].tokens[0][0] == ':'; }

  void skip_section() {
    while (!at_section_end()) ++i_;
  }

  void expect_tokens(const Line& line, std::size_t count) const {
    if (line.tokens.size() != count)
      file_.fail(line, acclaim::quoted(line.tokens[0]) + " takes " + std::to_string(count - 1) +
                           " value(s), found " + std::to_string(line.tokens.size() - 1));
  }

  Eigen::Vector3d vector3(const Line& line, std::size_t first, std::string_view what) const {
    return {file_.number(line, line.tokens[first], what),
            file_.number(line, line.tokens[first + 1], what),
            file_.number(line, line.tokens[first + 2], what)};
  }

  AxisOrder axis_order(const Line& line, std::string_view token) const {
    const std::optional<AxisOrder> order = acclaim::axis_order_from_token(token);
    if (!order)
      file_.fail(line, "axis order " + acclaim::quoted(token) + " is not a permutation of XYZ");
    return *order;
  }

  std::vector<Dof> dofs(const Line& line) const {
    std::vector<Dof> out;
    for (std::size_t t = 1; t < line.tokens.size(); ++t) {
      const std::optional<Dof> dof = acclaim::dof_from_token(line.tokens[t]);
      if (!dof)
        file_.fail(line, "unknown dof " + acclaim::quoted(line.tokens[t]) +
                             " (expected tx ty tz rx ry rz l)");
      out.push_back(*dof);
    }
    return out;
  }

  void parse_units() {
    for (; !at_section_end(); ++i_) {
      const Line& line = lines_[i_];
      const std::string_view key = line.tokens[0];
      if (iequals(key, "length")) {
        expect_tokens(line, 2);
        length_unit_ = file_.number(line, line.tokens[1], "the length unit");
        if (!(length_unit_ > 0.0)) file_.fail(line, "the length unit must be positive");
      } else if (iequals(key, "angle")) {
        expect_tokens(line, 2);
        const std::string unit = acclaim::lowercase(line.tokens[1]);
        if (unit == "deg" || unit == "degree" || unit == "degrees") {
          degrees_ = true;
        } else if (unit == "rad" || unit == "radian" || unit == "radians") {
          degrees_ = false;
        } else {
          file_.fail(line,
                     "angle unit " + acclaim::quoted(line.tokens[1]) + " is neither deg nor rad");
        }
      } else if (iequals(key, "mass")) {
        expect_tokens(line, 2);
        file_.number(line, line.tokens[1], "the mass unit");  // unused, but must be a number
      }
      // Other units (time, ...) do not affect the skeleton's geometry.
    }
  }

  void parse_root() {
    for (; !at_section_end(); ++i_) {
      const Line& line = lines_[i_];
      const std::string_view key = line.tokens[0];
      if (iequals(key, "order")) {
        root_.order = dofs(line);
        for (Dof dof : root_.order)
          if (dof == Dof::L) file_.fail(line, "the root cannot have a length (l) dof");
      } else if (iequals(key, "axis")) {
        expect_tokens(line, 2);
        root_.axis_order = axis_order(line, line.tokens[1]);
      } else if (iequals(key, "position")) {
        expect_tokens(line, 4);
        root_.position = vector3(line, 1, "the root position");
      } else if (iequals(key, "orientation")) {
        expect_tokens(line, 4);
        root_.orientation = vector3(line, 1, "the root orientation");
      } else {
        file_.fail(line, "unknown :root keyword " + acclaim::quoted(key));
      }
    }
  }

  void parse_bonedata() {
    while (!at_section_end()) {
      const Line& begin = lines_[i_++];
      if (!iequals(begin.tokens[0], "begin") || begin.tokens.size() != 1)
        file_.fail(begin, "expected 'begin' of a bone, found " + acclaim::quoted(begin.tokens[0]));
      RawBone bone;
      bone.line = begin.number;
      parse_bone(bone);
      if (bone.name.empty()) file_.fail(begin, "the bone has no name");
      if (!bone.has_direction) file_.fail(begin, "bone '" + bone.name + "' has no direction");
      if (!bone.has_length) file_.fail(begin, "bone '" + bone.name + "' has no length");
      if (bone.has_limits && bone.limits != bone.dofs.size())
        file_.fail(begin, "bone '" + bone.name + "' has " + std::to_string(bone.dofs.size()) +
                              " dofs but " + std::to_string(bone.limits) + " limits");
      if (bone.name == "root") file_.fail(begin, "a bone may not be named 'root'");
      if (!index_.emplace(bone.name, bones_.size()).second)
        file_.fail(begin, "a second bone named '" + bone.name + "'");
      bones_.push_back(std::move(bone));
    }
  }

  // Reads the keywords of one bone up to its `end`.
  void parse_bone(RawBone& bone) {
    for (;;) {
      if (at_section_end() || iequals(lines_[i_].tokens[0], "begin"))
        throw pgm::ParseError(file_.name(), bone.line, "bone block has no 'end'");
      const Line& line = lines_[i_++];
      const std::string_view key = line.tokens[0];
      if (iequals(key, "end")) {
        expect_tokens(line, 1);
        return;
      } else if (iequals(key, "name")) {
        expect_tokens(line, 2);
        bone.name = std::string(line.tokens[1]);
      } else if (iequals(key, "id") || iequals(key, "bodymass") || iequals(key, "cofmass")) {
        expect_tokens(line, 2);  // not needed for kinematics
      } else if (iequals(key, "direction")) {
        expect_tokens(line, 4);
        bone.direction = vector3(line, 1, "the direction");
        bone.has_direction = true;
      } else if (iequals(key, "length")) {
        expect_tokens(line, 2);
        bone.length = file_.number(line, line.tokens[1], "the length");
        if (bone.length < 0.0) file_.fail(line, "the bone length is negative");
        bone.has_length = true;
      } else if (iequals(key, "axis")) {
        expect_tokens(line, 5);
        bone.axis_angles = vector3(line, 1, "the axis angle");
        bone.axis_order = axis_order(line, line.tokens[4]);
      } else if (iequals(key, "dof")) {
        bone.dofs = dofs(line);
      } else if (iequals(key, "limits")) {
        bone.has_limits = true;
        bone.limits = parse_limits(line);
      } else {
        file_.fail(line, "unknown bone keyword " + acclaim::quoted(key));
      }
    }
  }

  // `limits (lo hi)` and one `(lo hi)` line per further dof; returns how many pairs there were.
  std::size_t parse_limits(const Line& first) {
    const auto offset = static_cast<std::size_t>(first.tokens[0].size());
    std::size_t pairs = parse_limit_pairs(first, first.text.substr(offset));
    while (i_ < lines_.size() && lines_[i_].tokens[0][0] == '(') {
      pairs += parse_limit_pairs(lines_[i_], lines_[i_].text);
      ++i_;
    }
    return pairs;
  }

  std::size_t parse_limit_pairs(const Line& line, std::string_view text) const {
    std::size_t pairs = 0;
    for (std::size_t at = 0;;) {
      while (at < text.size() && (text[at] == ' ' || text[at] == '\t' || text[at] == '\r')) ++at;
      if (at == text.size()) return pairs;
      const std::size_t close = text.find(')', at);
      if (text[at] != '(' || close == std::string_view::npos)
        file_.fail(line, "a limit must be written (min max)");
      std::vector<std::string_view> values;
      const std::string_view inside = text.substr(at + 1, close - at - 1);
      for (std::size_t k = 0; k < inside.size();) {
        const auto separator = [](char c) {
          return c == ' ' || c == '\t' || c == ',' || c == '\r';
        };
        while (k < inside.size() && separator(inside[k])) ++k;
        const std::size_t start = k;
        while (k < inside.size() && !separator(inside[k])) ++k;
        if (k > start) values.push_back(inside.substr(start, k - start));
      }
      if (values.size() != 2) file_.fail(line, "a limit must be written (min max)");
      const double low = file_.number_or_infinity(line, values[0], "the lower limit");
      const double high = file_.number_or_infinity(line, values[1], "the upper limit");
      if (low > high) file_.fail(line, "a limit's minimum is above its maximum");
      ++pairs;
      at = close + 1;
    }
  }

  void parse_hierarchy(const Line& section) {
    if (at_section_end() || !iequals(lines_[i_].tokens[0], "begin") ||
        lines_[i_].tokens.size() != 1)
      file_.fail(section, ":hierarchy must start with 'begin'");
    ++i_;
    for (;;) {
      if (at_section_end()) file_.fail(section, ":hierarchy has no 'end'");
      const Line& line = lines_[i_++];
      if (iequals(line.tokens[0], "end") && line.tokens.size() == 1) return;
      const int parent = bone_number(line, line.tokens[0]);
      for (std::size_t t = 1; t < line.tokens.size(); ++t) {
        const int child = bone_number(line, line.tokens[t]);
        if (child == 0) file_.fail(line, "the root cannot be a child");
        if (parent_of_.count(child))
          file_.fail(line, "bone " + acclaim::quoted(line.tokens[t]) + " has a second parent");
        parent_of_[child] = parent;
        children_[parent].push_back(child);
      }
    }
  }

  // 0 for the root, 1 + the bonedata index for a bone.
  int bone_number(const Line& line, std::string_view name) const {
    if (name == "root") return 0;
    const auto found = index_.find(std::string(name));
    if (found == index_.end())
      file_.fail(line, "unknown bone " + acclaim::quoted(name) + " in the hierarchy");
    return static_cast<int>(found->second) + 1;
  }

  Skeleton build() {
    const double angle = degrees_ ? std::numbers::pi / 180.0 : 1.0;
    skeleton_.metres_per_unit = 0.0254 / length_unit_;  // CMU: `length 0.45` = 1/0.45 inch
    const double scale = skeleton_.metres_per_unit;
    skeleton_.root_order = root_.order;
    skeleton_.root_position = root_.position * scale;
    skeleton_.root_axis = euler_rotation(root_.axis_order, root_.orientation * angle);
    if (!skeleton_.root_position.allFinite() || !skeleton_.root_axis.allFinite())
      throw pgm::ParseError(file_.name(), 0, "the root position or orientation is out of range");
    Bone root;
    root.name = "root";
    root.dofs = root_.order;
    root.axis = skeleton_.root_axis;
    skeleton_.bones.push_back(root);

    // Bonedata order, except that a bone listed before its parent moves after it (a stable
    // topological sort: always the first bone in file order whose parent is placed). For CMU
    // files that is the file's order, and a skeleton written by write_asf reads back unchanged.
    std::vector<int> placed(bones_.size() + 1, -1);  // bone number -> index in skeleton_.bones
    placed[0] = 0;
    std::priority_queue<int, std::vector<int>, std::greater<>> ready;
    const auto release_children = [&](int number) {
      const auto found = children_.find(number);
      if (found == children_.end()) return;
      for (int child : found->second) ready.push(child);
    };
    release_children(0);
    while (!ready.empty()) {
      const int number = ready.top();
      ready.pop();
      const RawBone& raw = bones_[static_cast<std::size_t>(number - 1)];
      Bone bone;
      bone.name = raw.name;
      bone.parent = placed[static_cast<std::size_t>(parent_of_.at(number))];
      const double norm = raw.direction.norm();
      if (!(std::isfinite(norm) && norm > 1e-12))
        throw pgm::ParseError(
            file_.name(), raw.line,
            "bone '" + raw.name + "' has a direction of zero or non-finite length");
      bone.direction = raw.direction / norm;
      bone.length = raw.length * scale;
      if (!std::isfinite(bone.length))
        throw pgm::ParseError(file_.name(), raw.line, "bone '" + raw.name + "' is too long");
      bone.axis = euler_rotation(raw.axis_order, raw.axis_angles * angle);
      if (!bone.axis.allFinite())
        throw pgm::ParseError(file_.name(), raw.line,
                              "bone '" + raw.name + "' has an axis out of range");
      bone.dofs = raw.dofs;
      placed[static_cast<std::size_t>(number)] = static_cast<int>(skeleton_.bones.size());
      skeleton_.bones.push_back(std::move(bone));
      release_children(number);
    }
    for (std::size_t b = 0; b < bones_.size(); ++b)
      if (placed[b + 1] < 0)
        throw pgm::ParseError(
            file_.name(), bones_[b].line,
            "bone '" + bones_[b].name + "' is not connected to the root in :hierarchy");
    return std::move(skeleton_);
  }

  const acclaim::TextFile& file_;
  const std::vector<Line>& lines_;
  std::size_t i_ = 0;  // the next line to read

  double length_unit_ = 1.0;
  bool degrees_ = true;
  RawRoot root_;
  std::vector<RawBone> bones_;
  std::unordered_map<std::string, std::size_t> index_;  // name -> bones_ index
  std::unordered_map<int, int> parent_of_;              // bone number -> parent's number
  std::unordered_map<int, std::vector<int>> children_;  // parent number -> children
  Skeleton skeleton_;
};

}  // namespace

Skeleton read_asf(const std::filesystem::path& path) {
  const acclaim::TextFile file(path);
  return AsfParser(file).parse();
}

}  // namespace registration
