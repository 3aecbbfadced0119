#pragma once
// `mocapreg register`: one frame of a marker file onto a mesh, as RESULT.json.

#include <string>
#include <vector>

#include "registration/registrar.hpp"
#include "registration/result_io.hpp"

namespace mocapreg {

struct RegisterArgs {
  std::string mesh, markers, priors, marker_set, skeleton, motion, output, export_ply;
  std::vector<std::string> mesh_groups;
  std::string mesh_units = "auto", frame = "auto", method = "articulated", kernel = "auto";
  std::string frames;  // A:B:STEP: register these frames and fuse them (overrides frame)
  double delta_frac = 0.02, sigma_frac = 0.02;
  bool quiet = false;
};

// Reads the inputs, registers the chosen frame and returns the result with what to record
// about the run. Errors name the file they come from.
struct RegisterOutcome {
  registration::Registration result;
  registration::RunInfo info;
};
RegisterOutcome register_frame(const RegisterArgs& args);

// register_frame, then RESULT.json (and the PLY when asked); prints a summary unless quiet.
int run_register(const RegisterArgs& args);

}  // namespace mocapreg
