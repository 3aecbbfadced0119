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

MarkerSet MarkerSet::from_json(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    fail(source, std::string("not valid JSON (") + e.what() + ")");
  }
  if (!j.is_object()) fail(source, "the top level must be an object");
  MarkerSet set;
  set.name_ = string_field(j, "name", source, "top level");

  // Parts first, by name; parents are resolved once all are known.
  const json& parts = array_field(j, "parts", source, "top level");
  if (parts.empty()) fail(source, "no parts");
  std::map<std::string, int> part_index;
  std::vector<std::string> parent_names, connecting_names;
  for (const json& pj : parts) {
    if (!pj.is_object()) fail(source, "every part must be an object");
    BodyPartDef part;
    part.name = string_field(pj, "name", source, "a part");
    if (part.name.empty()) fail(source, "a part has no name");
    const std::string where = "part \"" + part.name + "\"";
    if (!part_index.emplace(part.name, int(set.parts_.size())).second)
      fail(source, where + " is listed twice");
    part.bone = string_field(pj, "bone", source, where);
    parent_names.push_back(string_field(pj, "parent", source, where));
    connecting_names.push_back(string_field(pj, "connecting", source, where));
    for (const json& mj : array_field(pj, "markers", source, where)) {
      if (!mj.is_string() || mj.get<std::string>().empty())
        fail(source, where + ": marker names must be non-empty strings");
      const std::string m = mj.get<std::string>();
      if (set.find(m) >= 0) fail(source, "marker " + m + " is in more than one part");
      part.markers.push_back(int(set.markers_.size()));
      set.markers_.push_back(m);
      set.part_of_.push_back(int(set.parts_.size()));
    }
    if (part.markers.empty()) fail(source, where + " has no markers");
    set.parts_.push_back(std::move(part));
  }

  for (std::size_t p = 0; p < set.parts_.size(); ++p) {
    const std::string where = "part \"" + set.parts_[p].name + "\"";
    if (parent_names[p].empty()) {
      if (set.root_part_ >= 0)
        fail(source, "two root parts (" + set.parts_[std::size_t(set.root_part_)].name + ", " +
                         set.parts_[p].name + "); every part but one needs a parent");
      set.root_part_ = int(p);
      if (!connecting_names[p].empty())
        fail(source, where + " is the root: it has no connecting marker");
      continue;
    }
    const auto it = part_index.find(parent_names[p]);
    if (it == part_index.end())
      fail(source, where + ": unknown parent \"" + parent_names[p] + "\"");
    set.parts_[p].parent = it->second;
    if (connecting_names[p].empty()) fail(source, where + " needs a connecting marker");
    const int c = set.find(connecting_names[p]);
    if (c < 0) fail(source, where + ": unknown connecting marker " + connecting_names[p]);
    // The junction lies between the part and its parent, so its marker is in one of them.
    const int cp = set.part_of_[std::size_t(c)];
    if (cp != int(p) && cp != set.parts_[p].parent)
      fail(source, where + ": connecting marker " + connecting_names[p] +
                       " must belong to the part or its parent");
    set.parts_[p].connecting = c;
  }
  if (set.root_part_ < 0) fail(source, "no root part (a part with \"parent\": null)");
  // Every part reaches the root without a cycle.
  for (std::size_t p = 0; p < set.parts_.size(); ++p) {
    int q = int(p);
    for (std::size_t hops = 0; q != set.root_part_; ++hops) {
      if (hops > set.parts_.size())
        fail(source, "the parts form a cycle through \"" + set.parts_[p].name + "\"");
      q = set.parts_[std::size_t(q)].parent;
    }
  }

  const auto marker_ref = [&](const json& mj, const std::string& where) {
    if (!mj.is_string()) fail(source, where + ": marker names must be strings");
    const int m = set.find(mj.get<std::string>());
    if (m < 0) fail(source, where + ": unknown marker " + mj.get<std::string>());
    return m;
  };
  const std::string root = string_field(j, "root_marker", source, "top level");
  if (!root.empty()) set.root_marker_ = marker_ref(json(root), "root_marker");

  std::vector<char> in_step(set.markers_.size(), 0);
  if (j.contains("steps")) {
    for (const json& sj : array_field(j, "steps", source, "top level")) {
      if (!sj.is_array()) fail(source, "every step must be an array of marker names");
      std::vector<int> step;
      for (const json& mj : sj) {
        const int m = marker_ref(mj, "steps");
        if (in_step[std::size_t(m)])
          fail(source, "marker " + set.markers_[std::size_t(m)] + " is in more than one step");
        in_step[std::size_t(m)] = 1;
        step.push_back(m);
      }
      if (!step.empty()) set.steps_.push_back(std::move(step));
    }
  }
  // Markers no step names join in a last step, so every marker is registered.
  std::vector<int> rest;
  for (std::size_t m = 0; m < set.markers_.size(); ++m)
    if (!in_step[m]) rest.push_back(int(m));
  if (!rest.empty()) set.steps_.push_back(std::move(rest));

  if (j.contains("limbs")) {
    for (const json& lj : array_field(j, "limbs", source, "top level")) {
      if (!lj.is_array() || lj.size() != 3)
        fail(source, "every limb must be three marker names (proximal, joint, distal)");
      set.limbs_.push_back(
          {marker_ref(lj[0], "limbs"), marker_ref(lj[1], "limbs"), marker_ref(lj[2], "limbs")});
    }
  }
  if (j.contains("segments")) {
    for (const json& sj : array_field(j, "segments", source, "top level")) {
      if (!sj.is_object()) fail(source, "every segment must be an object");
      SegmentDef seg;
      seg.name = string_field(sj, "name", source, "a segment");
      const std::string where = "segment \"" + seg.name + "\"";
      for (const json& mj : array_field(sj, "markers", source, where)) {
        const int m = marker_ref(mj, where);
        if (std::find(seg.markers.begin(), seg.markers.end(), m) != seg.markers.end())
          fail(source, where + " lists " + set.markers_[std::size_t(m)] + " twice");
        seg.markers.push_back(m);
      }
      if (seg.markers.size() < 2) fail(source, where + " needs at least two markers");
      seg.bone = string_field(sj, "bone", source, where);
      const std::string parent = string_field(sj, "parent", source, where);
      if (!parent.empty()) {
        // Parents come first, so the listing order is an order in which to fit them.
        for (std::size_t g = 0; g < set.segments_.size(); ++g)
          if (set.segments_[g].name == parent) seg.parent = int(g);
        if (seg.parent < 0)
          fail(source, where + ": parent \"" + parent + "\" is not a segment listed before it");
      }
      if (sj.contains("joint")) {
        if (seg.parent < 0) fail(source, where + ": a joint needs a parent");
        const json& jj = sj["joint"];
        if (!jj.is_object()) fail(source, where + ": \"joint\" must be an object");
        SegmentJoint joint;
        for (const json& mj : array_field(jj, "markers", source, where + " joint"))
          joint.markers.push_back(marker_ref(mj, where + " joint"));
        if (joint.markers.empty()) fail(source, where + ": a joint needs markers");
        if (jj.contains("along")) {
          const json& aj = jj["along"];
          if (!aj.is_array() || aj.size() != 2)
            fail(source, where + ": joint \"along\" must be two marker names");
          joint.from = marker_ref(aj[0], where + " joint");
          joint.to = marker_ref(aj[1], where + " joint");
          if (joint.from == joint.to) fail(source, where + ": joint \"along\" needs two markers");
        }
        for (const auto& [key, value] :
             {std::pair{"distance", &joint.distance}, std::pair{"weight", &joint.weight}}) {
          if (!jj.contains(key)) continue;
          if (!jj[key].is_number() || !std::isfinite(jj[key].get<double>()))
            fail(source, where + ": joint \"" + key + "\" must be a number");
          *value = jj[key].get<double>();
        }
        if (joint.distance != 0.0 && joint.from < 0)
          fail(source, where + ": a joint distance needs \"along\"");
        if (!(joint.weight > 0.0)) fail(source, where + ": joint weight must be positive");
        seg.joint = joint;
      }
      set.segments_.push_back(std::move(seg));
    }
  }
  if (j.contains("trunk")) {
    for (const json& pj : array_field(j, "trunk", source, "top level")) {
      const auto it = pj.is_string() ? part_index.find(pj.get<std::string>()) : part_index.end();
      if (it == part_index.end()) fail(source, "trunk: unknown part " + pj.dump());
      set.trunk_parts_.push_back(it->second);
    }
  } else {
    set.trunk_parts_ = {set.root_part_};
  }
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
