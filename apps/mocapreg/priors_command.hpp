#pragma once
// `mocapreg priors`: the first step's priors proposed from the mesh (registration/mesh_priors.hpp).

#include <string>
#include <vector>

#include "registration/mesh.hpp"

namespace mocapreg {

struct PriorsArgs {
  std::string mesh, output, report;
  std::vector<std::string> mesh_groups;
  registration::MeshReadOptions mesh_options;
  std::string up = "auto", front = "auto";
  bool all = false;  // write all 41 proposals, not only the paper's 11
};

int run_priors(const PriorsArgs& args);

}  // namespace mocapreg
