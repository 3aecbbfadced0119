#include "registration/marker_set.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "markers/marker_set_text.hpp"
#include "pgm/error.hpp"

namespace registration {

namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& source, const std::string& what) {
  throw pgm::ParseError(source, 0, "marker set: " + what);
}

std::string string_field(const json& j, const char* key, const std::string& source,
                         const std::string& where) {
  if (!j.contains(key) || j[key].is_null()) return {};
  if (!j[key].is_string()) fail(source, where + ": \"" + key + "\" must be a string");
  return j[key].get<std::string>();
}

const json& array_field(const json& j, const char* key, const std::string& source,
                        const std::string& where) {
  if (!j.contains(key) || !j[key].is_array())
    fail(source, where + ": \"" + key + "\" must be an array");
  return j[key];
}

}  // namespace

int MarkerSet::find(const std::string& marker) const {
  const auto it = std::find(markers_.begin(), markers_.end(), marker);
  return it == markers_.end() ? -1 : int(it - markers_.begin());
}

// The parts of from_json, in the order it calls them; each fails naming `source`.
struct MarkerSet::Parser {
  const std::string& source;
  MarkerSet& set;
  std::map<std::string, int> part_index;
  std::vector<std::string> parent_names, connecting_names;  // per part, as written

  [[noreturn]] void fail(const std::string& what) const { registration::fail(source, what); }
  std::string string_of(const json& j, const char* key, const std::string& where) const {
    return string_field(j, key, source, where);
  }
  const json& array_of(const json& j, const char* key, const std::string& where) const {
    return array_field(j, key, source, where);
  }
  int marker_ref(const json& mj, const std::string& where) const {
    if (!mj.is_string()) fail(where + ": marker names must be strings");
    const int m = set.find(mj.get<std::string>());
    if (m < 0) fail(where + ": unknown marker " + mj.get<std::string>());
    return m;
  }

  void part(const json& pj);
  void link_part(std::size_t p);
  void check_tree() const;
  void steps(const json& j);
  void limbs(const json& j);
  void segment(const json& sj);
  SegmentJoint joint(const json& jj, const std::string& where) const;
  void trunk(const json& j);
};

// A part and its markers, by name; its parent and connecting marker are resolved by link_part
// once every part is known.
void MarkerSet::Parser::part(const json& pj) {
  if (!pj.is_object()) fail("every part must be an object");
  BodyPartDef part;
  part.name = string_of(pj, "name", "a part");
  if (part.name.empty()) fail("a part has no name");
  const std::string where = "part \"" + part.name + "\"";
  if (!part_index.emplace(part.name, int(set.parts_.size())).second)
    fail(where + " is listed twice");
  part.bone = string_of(pj, "bone", where);
  parent_names.push_back(string_of(pj, "parent", where));
  connecting_names.push_back(string_of(pj, "connecting", where));
  for (const json& mj : array_of(pj, "markers", where)) {
    if (!mj.is_string() || mj.get<std::string>().empty())
      fail(where + ": marker names must be non-empty strings");
    const std::string m = mj.get<std::string>();
    if (set.find(m) >= 0) fail("marker " + m + " is in more than one part");
    part.markers.push_back(int(set.markers_.size()));
    set.markers_.push_back(m);
    set.part_of_.push_back(int(set.parts_.size()));
  }
  if (part.markers.empty()) fail(where + " has no markers");
  set.parts_.push_back(std::move(part));
}

void MarkerSet::Parser::link_part(std::size_t p) {
  const std::string where = "part \"" + set.parts_[p].name + "\"";
  if (parent_names[p].empty()) {
    if (set.root_part_ >= 0)
      fail("two root parts (" + set.parts_[std::size_t(set.root_part_)].name + ", " +
           set.parts_[p].name + "); every part but one needs a parent");
    set.root_part_ = int(p);
    if (!connecting_names[p].empty()) fail(where + " is the root: it has no connecting marker");
    return;
  }
  const auto it = part_index.find(parent_names[p]);
  if (it == part_index.end()) fail(where + ": unknown parent \"" + parent_names[p] + "\"");
  set.parts_[p].parent = it->second;
  if (connecting_names[p].empty()) fail(where + " needs a connecting marker");
  const int c = set.find(connecting_names[p]);
  if (c < 0) fail(where + ": unknown connecting marker " + connecting_names[p]);
  // The junction lies between the part and its parent, so its marker is in one of them.
  const int cp = set.part_of_[std::size_t(c)];
  if (cp != int(p) && cp != set.parts_[p].parent)
    fail(where + ": connecting marker " + connecting_names[p] +
         " must belong to the part or its parent");
  set.parts_[p].connecting = c;
}

// One root, and every part reaches it without a cycle.
void MarkerSet::Parser::check_tree() const {
  if (set.root_part_ < 0) fail("no root part (a part with \"parent\": null)");
  for (std::size_t p = 0; p < set.parts_.size(); ++p) {
    int q = int(p);
    for (std::size_t hops = 0; q != set.root_part_; ++hops) {
      if (hops > set.parts_.size())
        fail("the parts form a cycle through \"" + set.parts_[p].name + "\"");
      q = set.parts_[std::size_t(q)].parent;
    }
  }
}

// The steps as listed; markers no step names join in a last step, so every marker is
// registered.
void MarkerSet::Parser::steps(const json& j) {
  std::vector<char> in_step(set.markers_.size(), 0);
  if (j.contains("steps")) {
    for (const json& sj : array_of(j, "steps", "top level")) {
      if (!sj.is_array()) fail("every step must be an array of marker names");
      std::vector<int> step;
      for (const json& mj : sj) {
        const int m = marker_ref(mj, "steps");
        if (in_step[std::size_t(m)])
          fail("marker " + set.markers_[std::size_t(m)] + " is in more than one step");
        in_step[std::size_t(m)] = 1;
        step.push_back(m);
      }
      if (!step.empty()) set.steps_.push_back(std::move(step));
    }
  }
  std::vector<int> rest;
  for (std::size_t m = 0; m < set.markers_.size(); ++m)
    if (!in_step[m]) rest.push_back(int(m));
  if (!rest.empty()) set.steps_.push_back(std::move(rest));
}

void MarkerSet::Parser::limbs(const json& j) {
  if (!j.contains("limbs")) return;
  for (const json& lj : array_of(j, "limbs", "top level")) {
    if (!lj.is_array() || lj.size() != 3)
      fail("every limb must be three marker names (proximal, joint, distal)");
    set.limbs_.push_back(
        {marker_ref(lj[0], "limbs"), marker_ref(lj[1], "limbs"), marker_ref(lj[2], "limbs")});
  }
}

void MarkerSet::Parser::segment(const json& sj) {
  if (!sj.is_object()) fail("every segment must be an object");
  SegmentDef seg;
  seg.name = string_of(sj, "name", "a segment");
  const std::string where = "segment \"" + seg.name + "\"";
  for (const json& mj : array_of(sj, "markers", where)) {
    const int m = marker_ref(mj, where);
    if (std::find(seg.markers.begin(), seg.markers.end(), m) != seg.markers.end())
      fail(where + " lists " + set.markers_[std::size_t(m)] + " twice");
    seg.markers.push_back(m);
  }
  if (seg.markers.size() < 2) fail(where + " needs at least two markers");
  seg.bone = string_of(sj, "bone", where);
  const std::string parent = string_of(sj, "parent", where);
  if (!parent.empty()) {
    // Parents come first, so the listing order is an order in which to fit them.
    for (std::size_t g = 0; g < set.segments_.size(); ++g)
      if (set.segments_[g].name == parent) seg.parent = int(g);
    if (seg.parent < 0)
      fail(where + ": parent \"" + parent + "\" is not a segment listed before it");
  }
  if (sj.contains("joint")) {
    if (seg.parent < 0) fail(where + ": a joint needs a parent");
    seg.joint = joint(sj["joint"], where);
  }
  set.segments_.push_back(std::move(seg));
}

SegmentJoint MarkerSet::Parser::joint(const json& jj, const std::string& where) const {
  if (!jj.is_object()) fail(where + ": \"joint\" must be an object");
  SegmentJoint joint;
  for (const json& mj : array_of(jj, "markers", where + " joint"))
    joint.markers.push_back(marker_ref(mj, where + " joint"));
  if (joint.markers.empty()) fail(where + ": a joint needs markers");
  if (jj.contains("weights")) {
    const json& wj = jj["weights"];
    if (!wj.is_array() || wj.size() != joint.markers.size())
      fail(where + ": joint \"weights\" must be one number per marker");
    double total = 0.0;
    for (const json& w : wj) {
      if (!w.is_number() || !std::isfinite(w.get<double>()))
        fail(where + ": joint \"weights\" must be numbers");
      joint.marker_weights.push_back(w.get<double>());
      total += joint.marker_weights.back();
    }
    // An affine combination, so that the point moves with the markers.
    if (std::abs(total - 1.0) > 1e-9) fail(where + ": joint \"weights\" must sum to 1");
  }
  if (jj.contains("along")) {
    const json& aj = jj["along"];
    if (!aj.is_array() || aj.size() != 2)
      fail(where + ": joint \"along\" must be two marker names");
    joint.from = marker_ref(aj[0], where + " joint");
    joint.to = marker_ref(aj[1], where + " joint");
    if (joint.from == joint.to) fail(where + ": joint \"along\" needs two markers");
  }
  for (const auto& [key, value] :
       {std::pair{"distance", &joint.distance}, std::pair{"weight", &joint.weight}}) {
    if (!jj.contains(key)) continue;
    if (!jj[key].is_number() || !std::isfinite(jj[key].get<double>()))
      fail(where + ": joint \"" + key + "\" must be a number");
    *value = jj[key].get<double>();
  }
  if (joint.distance != 0.0 && joint.from < 0) fail(where + ": a joint distance needs \"along\"");
  if (!(joint.weight > 0.0)) fail(where + ": joint weight must be positive");
  return joint;
}

void MarkerSet::Parser::trunk(const json& j) {
  if (!j.contains("trunk")) {
    set.trunk_parts_ = {set.root_part_};
    return;
  }
  for (const json& pj : array_of(j, "trunk", "top level")) {
    const auto it = pj.is_string() ? part_index.find(pj.get<std::string>()) : part_index.end();
    if (it == part_index.end()) fail("trunk: unknown part " + pj.dump());
    set.trunk_parts_.push_back(it->second);
  }
}

MarkerSet MarkerSet::from_json(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    fail(source, std::string("not valid JSON (") + e.what() + ")");
  }
  if (!j.is_object()) fail(source, "the top level must be an object");
  MarkerSet set;
  Parser parse{source, set, {}, {}, {}};
  set.name_ = parse.string_of(j, "name", "top level");
  const json& parts = parse.array_of(j, "parts", "top level");
  if (parts.empty()) parse.fail("no parts");
  for (const json& pj : parts) parse.part(pj);
  for (std::size_t p = 0; p < set.parts_.size(); ++p) parse.link_part(p);
  parse.check_tree();
  const std::string root = parse.string_of(j, "root_marker", "top level");
  if (!root.empty()) set.root_marker_ = parse.marker_ref(json(root), "root_marker");
  parse.steps(j);
  parse.limbs(j);
  if (j.contains("segments"))
    for (const json& sj : parse.array_of(j, "segments", "top level")) parse.segment(sj);
  parse.trunk(j);
  return set;
}

MarkerSet MarkerSet::read(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw pgm::ParseError(path.string(), 0, "cannot open the marker set file");
  std::ostringstream text;
  text << in.rdbuf();
  return from_json(text.str(), path.string());
}

const MarkerSet& MarkerSet::cmu41() {
  // Parsed once; immutable afterwards (a constant, not mutable global state).
  static const MarkerSet set = from_json(detail::cmu41_marker_set_json(), "<built-in CMU41>");
  return set;
}

std::vector<int> MarkerSet::part_path(int a, int b) const {
  std::vector<int> up_a{a}, up_b{b};
  while (up_a.back() != root_part_) up_a.push_back(parts_[std::size_t(up_a.back())].parent);
  while (up_b.back() != root_part_) up_b.push_back(parts_[std::size_t(up_b.back())].parent);
  // Drop the common tail above the lowest common ancestor, keeping the ancestor once.
  while (up_a.size() > 1 && up_b.size() > 1 && up_a[up_a.size() - 2] == up_b[up_b.size() - 2]) {
    up_a.pop_back();
    up_b.pop_back();
  }
  std::vector<int> path = up_a;
  for (std::size_t k = up_b.size() - 1; k-- > 0;) path.push_back(up_b[k]);
  return path;
}

std::vector<int> MarkerSet::waypoints(int a, int b) const {
  const std::vector<int> path = part_path(part_of(a), part_of(b));
  std::vector<int> out;
  // Going up from a part to its parent, or down from a parent into a child, crosses the child's
  // junction: its connecting marker.
  for (std::size_t k = 0; k + 1 < path.size(); ++k) {
    const int from = path[k], to = path[k + 1];
    const int child = parts_[std::size_t(from)].parent == to ? from : to;
    out.push_back(parts_[std::size_t(child)].connecting);
  }
  return out;
}

}  // namespace registration
