#pragma once
// `mocapreg report`: an HTML page of an existing RESULT.json on its mesh.

#include <string>

#include "registration/mesh.hpp"

namespace mocapreg {

struct ReportArgs {
  std::string result, mesh, truth, output;  // truth optional
  registration::MeshReadOptions mesh_options;
};

int run_report(const ReportArgs& args);

}  // namespace mocapreg
