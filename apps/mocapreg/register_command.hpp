#pragma once
// `mocapreg register`: one frame (or several, fused) of a marker file onto a mesh, as RESULT.json.

#include <string>

#include "registration/job.hpp"

namespace mocapreg {

struct RegisterArgs {
  registration::RegistrationRequest request;
  std::string output;      // RESULT.json
  std::string export_ply;  // a PLY of the mesh with the found and prior points, when set
  std::string export_glb;  // the same as a glTF binary scene, spheres coloured by confidence
  std::string report;      // an HTML page of the result (registration/report.hpp), when set
  bool quiet = false;
};

// register_trial, then the PLY (when asked) and RESULT.json; prints a summary unless quiet.
int run_register(const RegisterArgs& args);

}  // namespace mocapreg
