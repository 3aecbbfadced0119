#pragma once
// `mocapreg evaluate RESULT.json --truth TRUTH.json --mesh MESH`: per-marker errors and summary.

#include <string>

namespace mocapreg {

struct EvaluateArgs {
  std::string result, truth, mesh, mesh_units = "auto";
};

int run_evaluate(const EvaluateArgs& args);

}  // namespace mocapreg
