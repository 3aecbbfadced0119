#pragma once
// `mocapreg evaluate RESULT.json --truth TRUTH.json --mesh MESH`: per-marker errors and summary.

#include <string>

#include "registration/mesh.hpp"

namespace mocapreg {

struct EvaluateArgs {
  std::string result, truth, mesh;
  std::string report;  // an HTML page of the result with each marker's error, when set
  registration::MeshReadOptions mesh_options;
};

int run_evaluate(const EvaluateArgs& args);

}  // namespace mocapreg
