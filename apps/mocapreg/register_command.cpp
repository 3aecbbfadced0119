#include "register_command.hpp"

#include <iostream>

namespace mocapreg {

using namespace registration;

int run_register(const RegisterArgs& a) {
  RegistrationRequest request = a.request;
  if (!a.quiet)
    request.options.progress = [](const std::string& line) {
      std::cerr << "mocapreg: " << line << "\n";
    };
  const TrialRegistration out = register_trial(request);
  if (!a.export_ply.empty()) {
    std::vector<ColouredPoint> points;
    for (const PlacedMarker& m : out.result.markers) {
      points.push_back({out.mesh.V.row(m.prior_vertex).transpose(), {60, 110, 255}});
      points.push_back({m.position, {230, 40, 40}});
    }
    write_ply(a.export_ply, out.mesh, points, out.mesh.file_unit);
  }
  write_result(a.output, out.result, out.info);
  if (!a.quiet) {
    std::cerr << "mocapreg: placed " << out.result.markers.size() << " markers from "
              << (out.info.frames.size() > 1 ? std::to_string(out.info.frames.size()) + " frames"
                                             : "frame " + std::to_string(out.info.frame))
              << " (" << out.info.frame_choice << ") in " << out.result.seconds << " s";
    if (!out.result.missing.empty()) {
      std::cerr << "; missing:";
      for (const auto& m : out.result.missing) std::cerr << " " << m;
    }
    std::cerr << "\nmocapreg: wrote " << a.output << "\n";
  }
  return 0;
}

}  // namespace mocapreg
