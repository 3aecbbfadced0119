#pragma once
// `mocapreg register`: one frame of a marker file onto a mesh, as RESULT.json.

#include <string>
#include <vector>

#include "registration/registrar.hpp"
#include "registration/result_io.hpp"

namespace mocapreg {

// The method and its tuning, for `register` and `demo` alike.
struct MethodArgs {
  std::string method = "articulated", kernel = "auto";
  std::string marker_set;  // a marker set file (default: the built-in CMU41)
  double delta_frac = 0.02, sigma_frac = 0.02;
  double marker_offset = 0.012, joint_weight = 1.0, scale_range = 0.08;  // articulated
};
// RegistrationOptions from them (without progress). Throws pgm::Error for a bad value.
registration::RegistrationOptions registration_options(const MethodArgs& args);

struct RegisterArgs {
  std::string mesh, markers, priors, skeleton, motion, output, export_ply;
  std::vector<std::string> mesh_groups;
  std::string mesh_units = "auto", frame = "auto";
  std::string frames;  // A:B:STEP: register these frames and fuse them (overrides frame)
  MethodArgs method;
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
