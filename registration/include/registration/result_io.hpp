#pragma once
// The registration's files: priors in, RESULT.json out, and the demo's truth file.
//
//   priors.json   {"CLAV": 1234, ...}: marker name -> 0-based vertex of the mesh file
//   RESULT.json   {"markers": [{"name": "CLAV", "vertex": 1234, "position": [x, y, z],
//                               "step": 1, "prior_vertex": 1230}, ...],
//                  "missing": [...], "ignored": [...], "parameters": {...}, "steps": [...],
//                  "timing_s": {...}, "inputs": {...},
//                  "per_frame": [{"frame": 12, "markers": [...]}, ...]}   (several frames only)
//                                                           positions in the mesh file's units
//   truth.json    {"markers": {"CLAV": 1234, ...}, "height_m": 1.75, "parts": [...],
//                  "vertex_part": [...]}                    (synth::write_case)

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "registration/registration.hpp"

namespace registration {

// Throws pgm::ParseError naming the file when it is not a JSON object of non-negative integers.
std::map<std::string, int> read_priors(const std::filesystem::path& path);
void write_priors(const std::filesystem::path& path, const std::map<std::string, int>& priors);

// What the result file records about the run besides the registration itself.
struct RunInfo {
  std::string mesh, markers, priors, marker_set, skeleton, motion;  // input paths (or names)
  std::vector<std::string> mesh_groups;
  int frame = -1;  // 0-based frame index in the marker file (the first, when fused)
  std::vector<std::size_t> frames;  // every frame registered
  std::string frame_choice;         // "given" or "auto"
  double metres_per_unit = 1.0;     // of the mesh file: positions are written in its units
  std::string units = "m";
};

// Written to a temporary file and renamed. With `frames` (several frames fused: each one's own
// registration, in info.frames' order), each frame's placements go in "per_frame" too.
void write_result(const std::filesystem::path& path, const Registration& result,
                  const RunInfo& info, const std::vector<Registration>& frames = {});

// A "markers" array as read.
struct ResultMarkers {
  std::map<std::string, int> vertex;              // marker -> vertex
  std::map<std::string, double> confidence;       // marker -> confidence, where the file gives one
  std::map<std::string, int> step, prior_vertex;  // where the file gives them
  std::map<std::string, Eigen::Vector3d> fitted;  // "fitted_position", metres
};

// One frame's own placements ("per_frame").
struct ResultFrame {
  long long frame = 0;  // 0-based frame index in the marker file
  ResultMarkers markers;
};

struct ResultFile : ResultMarkers {
  std::vector<ResultFrame> frames;  // "per_frame": empty for a single frame
  std::vector<std::string> missing;
  std::string method;                    // "parameters"."method", or empty
  std::vector<std::string> mesh_groups;  // "inputs"."mesh_groups"
};
ResultFile read_result(const std::filesystem::path& path);

struct TruthFile {
  std::map<std::string, int> markers;
  double height_m = 0.0;
  std::vector<std::string> parts;  // part names
  std::vector<int> vertex_part;    // index into parts, per vertex (may be empty)
};
TruthFile read_truth(const std::filesystem::path& path);

}  // namespace registration
