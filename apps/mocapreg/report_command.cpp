#include "report_command.hpp"

#include <iostream>

#include "registration/report.hpp"
#include "registration/result_io.hpp"

namespace mocapreg {

using namespace registration;

int run_report(const ReportArgs& a) {
  const ResultFile result = read_result(a.result);
  const TriMesh mesh = read_mesh(a.mesh, a.mesh_options);
  TruthFile truth;
  if (!a.truth.empty()) truth = read_truth(a.truth);
  const std::string title = a.result + " on " + a.mesh;
  write_report(a.output, mesh,
               make_report(result, title, a.truth.empty() ? nullptr : &truth.markers));
  std::cerr << "mocapreg: wrote " << a.output << "\n";
  return 0;
}

}  // namespace mocapreg
