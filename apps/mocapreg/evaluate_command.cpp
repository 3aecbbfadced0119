#include "evaluate_command.hpp"

#include <iostream>
#include <map>

#include "pgm/error.hpp"
#include "registration/mesh.hpp"
#include "registration/report.hpp"
#include "registration/result_io.hpp"
#include "report.hpp"

namespace mocapreg {

using namespace registration;

int run_evaluate(const EvaluateArgs& a) {
  const ResultFile result = read_result(a.result);
  const TruthFile truth = read_truth(a.truth);
  const TriMesh mesh = read_mesh(a.mesh, a.mesh_options);
  if (!truth.vertex_part.empty() && truth.vertex_part.size() != std::size_t(mesh.num_vertices()))
    throw pgm::Error(a.truth + ": \"vertex_part\" has " + std::to_string(truth.vertex_part.size()) +
                     " entries but " + a.mesh + " has " + std::to_string(mesh.num_vertices()) +
                     " vertices: not this mesh's truth");
  const double height = truth.height_m > 0.0 ? truth.height_m : mesh_height(mesh);
  std::vector<MarkerError> errors;
  try {
    errors = marker_errors(result.vertex, truth.markers, mesh.V, height);
  } catch (const pgm::Error& e) {
    throw pgm::Error(a.result + ": " + e.what());
  }
  if (!a.report.empty())
    write_report(a.report, mesh,
                 make_report(result, a.result + " against " + a.truth, &truth.markers));
  const auto parts = true_parts(errors, truth);
  print_marker_errors(std::cout, errors, parts);
  std::cout << "\n";
  print_summary_header(std::cout, "");
  print_summary_row(std::cout, "all", summarise(errors));
  std::map<std::string, std::vector<double>> by_part;
  for (std::size_t k = 0; k < errors.size(); ++k)
    if (!parts[k].empty()) by_part[parts[k]].push_back(errors[k].error_mm);
  for (const std::string& p : truth.parts)
    if (by_part.count(p)) print_summary_row(std::cout, p, summarise(by_part[p]));
  std::vector<double> confidence, scored_errors;
  for (const auto& e : errors)
    if (const auto c = result.confidence.find(e.name); c != result.confidence.end()) {
      confidence.push_back(c->second);
      scored_errors.push_back(e.error_mm);
    }
  std::cout << describe_confidence(confidence, scored_errors);
  std::size_t unscored = 0;
  for (const auto& [name, v] : result.vertex) unscored += !truth.markers.count(name);
  if (unscored)
    std::cout << unscored << " placed markers have no true vertex in " << a.truth << "\n";
  if (!result.missing.empty()) {
    std::cout << "missing in the frame:";
    for (const auto& m : result.missing) std::cout << " " << m;
    std::cout << "\n";
  }
  return 0;
}

}  // namespace mocapreg
