#include "priors_command.hpp"

#include <iostream>

#include "pgm/error.hpp"
#include "registration/mesh_priors.hpp"
#include "registration/report.hpp"
#include "registration/result_io.hpp"

namespace mocapreg {

using namespace registration;

int run_priors(const PriorsArgs& a) {
  if (!a.report.empty()) require_report(a.report);
  const TriMesh mesh = read_mesh(a.mesh, a.mesh_options);
  const std::vector<int> candidates = vertices_of_groups(mesh, a.mesh_groups);
  PriorProposalOptions options;
  if (a.up != "auto") options.up = signed_axis_from_string(a.up);
  if (a.front != "auto") options.front = signed_axis_from_string(a.front);
  PriorProposal p;
  try {
    p = propose_priors(mesh, candidates, options);
  } catch (const pgm::Error& e) {
    throw pgm::Error(a.mesh + ": " + e.what());
  }
  const std::map<std::string, int> written = a.all ? p.priors : step_priors(p);
  write_priors(a.output, written);
  const std::string axes = "up " + p.up.name() + (p.up_detected ? " (detected)" : " (given)") +
                           ", front " + p.front.name() +
                           (p.front_detected ? " (detected)" : " (given)");
  if (!a.report.empty()) {
    Report report;
    report.title = "priors proposed on " + a.mesh + ": " + axes;
    report.method = "mesh priors";
    report.mesh_groups = a.mesh_groups;
    for (const auto& [name, vertex] : p.priors) report.markers.push_back({name, vertex, -1, 1});
    write_report(a.report, mesh, report);
  }
  std::cerr << "mocapreg: " << p.priors.size() << " proposals on " << a.mesh << ", " << axes
            << ", height " << p.height << " m\nmocapreg: wrote " << written.size() << " priors to "
            << a.output << "\n";
  return 0;
}

}  // namespace mocapreg
