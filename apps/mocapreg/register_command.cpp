#include "register_command.hpp"

#include <iostream>

#include "progress_line.hpp"
#include "registration/report.hpp"

namespace mocapreg {

using namespace registration;

namespace {

// The found vertex of each marker, coloured by its confidence, and the prior it started from.
std::vector<LabelledPoint> scene_points(const TrialRegistration& out) {
  std::vector<LabelledPoint> points;
  for (const PlacedMarker& m : out.result.markers) {
    std::array<unsigned char, 3> rgb{255, 150, 30};  // no confidence computed
    std::string label = m.name + " vertex " + std::to_string(m.vertex);
    if (m.confidence >= 0.0) {
      rgb = m.confidence >= kTrustedConfidence ? std::array<unsigned char, 3>{40, 190, 60}
                                               : std::array<unsigned char, 3>{230, 40, 40};
      label += " confidence " + std::to_string(m.confidence).substr(0, 4);
    }
    points.push_back({label, m.position, rgb});
    if (m.prior_vertex >= 0)
      points.push_back({m.name + " prior vertex " + std::to_string(m.prior_vertex),
                        out.mesh.V.row(m.prior_vertex).transpose(),
                        {60, 110, 255}});
  }
  return points;
}

}  // namespace

int run_register(const RegisterArgs& a) {
  if (!a.report.empty()) require_report(a.report);  // before the registration runs
  RegistrationRequest request = a.request;
  if (!a.quiet) request.options.progress = progress_line();
  const TrialRegistration out = register_trial(request);
  request.options.progress = nullptr;  // ends the progress line
  if (!a.export_ply.empty()) {
    std::vector<ColouredPoint> points;
    for (const PlacedMarker& m : out.result.markers) {
      points.push_back({out.mesh.V.row(m.prior_vertex).transpose(), {60, 110, 255}});
      points.push_back({m.position, {230, 40, 40}});
    }
    write_ply(a.export_ply, out.mesh, points, out.mesh.file_unit);
  }
  if (!a.export_glb.empty())
    write_glb(a.export_glb, out.mesh, scene_points(out), 0.008 * mesh_height(out.mesh));
  write_result(a.output, out.result, out.info, out.frames);
  if (!a.report.empty()) {
    const std::string frames = out.info.frames.size() > 1
                                   ? std::to_string(out.info.frames.size()) + " frames fused"
                                   : "frame " + std::to_string(out.info.frame);
    Report report =
        make_report(out.result, a.request.markers + " on " + a.request.mesh + ", " + frames);
    report.mesh_groups = a.request.mesh_groups;
    add_frames(report, out.frames, out.info.frames);
    write_report(a.report, out.mesh, report);
  }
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
