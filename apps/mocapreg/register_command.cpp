#include "register_command.hpp"

#include <iostream>

#include "pgm/error.hpp"
#include "registration/frame_choice.hpp"
#include "registration/mesh.hpp"

namespace mocapreg {

using namespace registration;

namespace {

// Runs `f`, prefixing the message of a plain pgm::Error (a ParseError already names its file).
template <class F>
auto naming(const std::string& file, F&& f) {
  try {
    return f();
  } catch (const pgm::ParseError&) {
    throw;
  } catch (const pgm::Error& e) {
    throw pgm::Error(file + ": " + e.what());
  }
}

std::size_t parse_frame(const std::string& text, const MarkerTrial& trial, const MarkerSet& set,
                        const std::string& file) {
  if (text == "auto") return least_flexion_frame(trial, set);
  std::size_t used = 0;
  long long k = -1;
  try {
    k = std::stoll(text, &used);
  } catch (const std::exception&) {
  }
  if (used != text.size() || k < 0)
    throw pgm::Error("--frame must be a 0-based frame index or 'auto', not '" + text + "'");
  if (std::size_t(k) >= trial.num_frames())
    throw pgm::Error(file + ": frame " + text + " is out of range (the file has " +
                     std::to_string(trial.num_frames()) + " frames, 0-based)");
  return std::size_t(k);
}

}  // namespace

RegisterOutcome register_frame(const RegisterArgs& a) {
  MeshReadOptions mesh_options;
  mesh_options.units = length_unit_from_string(a.mesh_units);
  const TriMesh mesh = read_mesh(a.mesh, mesh_options);
  const std::vector<int> candidates =
      naming(a.mesh, [&] { return vertices_of_groups(mesh, a.mesh_groups); });
  const MarkerSet set = a.marker_set.empty() ? MarkerSet::cmu41() : MarkerSet::read(a.marker_set);
  const auto priors = read_priors(a.priors);

  RegistrationOptions options;
  options.method = method_from_string(a.method);
  options.delta_frac = a.delta_frac;
  options.sigma_frac = a.sigma_frac;
  options.kernel = pgm::message_kernel_from_string(a.kernel);
  if (!a.quiet)
    options.progress = [](const std::string& line) { std::cerr << "mocapreg: " << line << "\n"; };
  const Registrar registrar =
      naming(a.priors, [&] { return Registrar(mesh, candidates, set, priors, options); });

  const MarkerTrial trial = read_markers(a.markers);
  const std::size_t frame = parse_frame(a.frame, trial, set, a.markers);

  std::vector<Eigen::Matrix3d> rotations;
  if (a.skeleton.empty() != a.motion.empty())
    throw pgm::Error("--skeleton and --motion go together (the ASF and its AMC)");
  if (!a.skeleton.empty()) {
    const Skeleton skeleton = read_asf(a.skeleton);
    const Motion motion = read_amc(a.motion, skeleton);
    if (frame >= motion.frames.size())
      throw pgm::Error(a.motion + ": has " + std::to_string(motion.frames.size()) +
                       " frames, but marker frame " + std::to_string(frame) + " was asked for");
    rotations = naming(a.skeleton, [&] {
      return part_rotations(set, skeleton, forward_kinematics(skeleton, motion.frames[frame]));
    });
  }

  RegisterOutcome out;
  out.result = naming(a.markers + " (frame " + std::to_string(frame) + ")", [&] {
    return registrar.run(trial.frame(frame), rotations.empty() ? nullptr : &rotations);
  });
  RunInfo& info = out.info;
  info.mesh = a.mesh;
  info.markers = a.markers;
  info.priors = a.priors;
  info.marker_set = a.marker_set.empty() ? set.name() + " (built-in)" : a.marker_set;
  info.skeleton = a.skeleton;
  info.motion = a.motion;
  info.mesh_groups = a.mesh_groups;
  info.frame = int(frame);
  info.frame_choice = a.frame == "auto" ? "auto" : "given";
  info.metres_per_unit = metres_per_unit(mesh.file_unit);
  info.units = to_string(mesh.file_unit);

  if (!a.export_ply.empty()) {
    std::vector<ColouredPoint> points;
    for (const PlacedMarker& m : out.result.markers) {
      points.push_back({mesh.V.row(m.prior_vertex).transpose(), {60, 110, 255}});
      points.push_back({m.position, {230, 40, 40}});
    }
    write_ply(a.export_ply, mesh, points, mesh.file_unit);
  }
  return out;
}

int run_register(const RegisterArgs& a) {
  const RegisterOutcome out = register_frame(a);
  write_result(a.output, out.result, out.info);
  if (!a.quiet) {
    std::cerr << "mocapreg: placed " << out.result.markers.size() << " markers from frame "
              << out.info.frame << " (" << out.info.frame_choice << ") in " << out.result.seconds
              << " s";
    if (!out.result.missing.empty()) {
      std::cerr << "; missing:";
      for (const auto& m : out.result.missing) std::cerr << " " << m;
    }
    std::cerr << "\nmocapreg: wrote " << a.output << "\n";
  }
  return 0;
}

}  // namespace mocapreg
