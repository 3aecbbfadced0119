#pragma once
// A marker set: the markers, the body-part tree they sit on, and the order of registration steps.
//
// The seed paper (section 3.3) simplifies the body to a tree of parts rooted at the pelvis. Each
// part but the root has a connecting marker that joins it to its parent part (RSHO for the right
// arm, LFWT for the left leg); distances along the body run through these markers. Markers join
// the registration in steps, connecting markers first. A marker set is a JSON data file:
//
//   {"name": "CMU41", "root_marker": "CLAV",
//    "parts": [{"name": "pelvis", "parent": null, "connecting": null, "bone": "root",
//               "markers": ["LFWT", ...]}, ...],
//    "steps": [["CLAV", ...], ...],
//    "limbs": [["LSHO", "LELB", "LWRA"], ...],
//    "trunk": ["pelvis", "torso", "back", "head"],
//    "segments": [{"name": "left_forearm", "bone": "lradius", "parent": "left_upper_arm",
//                  "markers": ["LELB", "LFRM", "LWRA", "LWRB"]}, ...]}
//
// "bone" (optional) names the skeleton bone whose rotation moves the part; "limbs" (optional) are
// (proximal, joint, distal) marker triples whose bend measures limb flexion (--frame auto);
// "segments" (optional) are near-rigid groups of markers, a tree of their own listed parents
// first: each optionally moved by a skeleton bone, joined to its parent at the markers they
// share (the joint: LELB between upper arm and forearm) or, where the frame has none of those,
// at its "joint" (optional: {"markers": [...], "weights": [...], "along": [from, to],
// "distance": d, "weight": w}, SegmentJoint). "trunk"
// (optional; default: the root part) are the parts that move together in every pose. Both are for
// the articulated method (articulated.hpp); the parts tree is the paper's.

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace registration {

// Where a segment joins its parent when the two share no marker, or none that the frame has:
// the mean of `markers` (or, with `marker_weights`, their affine combination: the elbow when its
// marker is missing is 2 FRM - (WRA + WRB) / 2, FRM being half-way down the forearm), moved
// `distance` (a fraction of the body height) along the direction from marker `from` to marker
// `to` when those are given (the shoulder joint centre below the acromion marker, down the
// sternum), pulling with `weight` times a shared marker's strength.
struct SegmentJoint {
  std::vector<int> markers;
  std::vector<double> marker_weights;  // one per marker, summing to 1; empty: the mean
  int from = -1, to = -1;
  double distance = 0.0;
  double weight = 1.0;
};

struct SegmentDef {
  std::string name;
  std::vector<int> markers;           // at least two
  std::string bone;                   // the skeleton bone that moves it, or empty
  int parent = -1;                    // index into MarkerSet::segments (listed earlier), or -1
  std::optional<SegmentJoint> joint;  // where the markers it shares with its parent fail, or none
};

struct BodyPartDef {
  std::string name;
  int parent = -1;           // index into MarkerSet::parts; -1 for the root
  int connecting = -1;       // marker joining this part to its parent; -1 for the root
  std::string bone;          // skeleton bone, or empty
  std::vector<int> markers;  // marker indices
};

class MarkerSet {
 public:
  // Parses and checks a marker set: a tree with one root listed first or anywhere, every marker
  // in exactly one part and at most one step, connecting markers that exist, known names in steps
  // and limbs. Throws pgm::ParseError naming `source` (a file name, or "<built-in CMU41>").
  static MarkerSet from_json(const std::string& text, const std::string& source);
  static MarkerSet read(const std::filesystem::path& path);
  // The CMU 41-marker set (registration/data/cmu41.json, compiled in).
  static const MarkerSet& cmu41();

  const std::string& name() const { return name_; }
  std::size_t size() const { return markers_.size(); }
  const std::vector<std::string>& markers() const { return markers_; }
  const std::string& marker(int m) const { return markers_[std::size_t(m)]; }
  int find(const std::string& marker) const;  // index, or -1
  const std::vector<BodyPartDef>& parts() const { return parts_; }
  const BodyPartDef& part(int p) const { return parts_[std::size_t(p)]; }
  int part_of(int marker) const { return part_of_[std::size_t(marker)]; }
  int root_part() const { return root_part_; }
  int root_marker() const { return root_marker_; }  // the MST root (CLAV), or -1
  // Registration steps after the first (whose markers are those given priors), in order.
  const std::vector<std::vector<int>>& steps() const { return steps_; }
  const std::vector<std::array<int, 3>>& limbs() const { return limbs_; }
  const std::vector<SegmentDef>& segments() const { return segments_; }
  const std::vector<int>& trunk_parts() const { return trunk_parts_; }

  // The parts on the tree path from part a to part b, both included.
  std::vector<int> part_path(int a, int b) const;
  // The connecting markers a body-tree path from marker a to marker b passes through, in order
  // (seed paper 3.3: the path in the part tree, through each crossed part's connecting marker).
  // Empty for two markers of one part.
  std::vector<int> waypoints(int a, int b) const;

 private:
  struct Parser;  // from_json's steps
  std::string name_;
  std::vector<std::string> markers_;
  std::vector<int> part_of_;
  std::vector<BodyPartDef> parts_;
  int root_part_ = -1, root_marker_ = -1;
  std::vector<std::vector<int>> steps_;
  std::vector<std::array<int, 3>> limbs_;
  std::vector<SegmentDef> segments_;
  std::vector<int> trunk_parts_;
};

}  // namespace registration
