#include "register_command.hpp"

#include <iostream>
#include <optional>

#include "pgm/error.hpp"
#include "registration/frame_choice.hpp"
#include "registration/fusion.hpp"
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

// A:B:STEP (0-based, B excluded, STEP 1 when left out; B may be left out for the end).
std::vector<std::size_t> parse_frame_range(const std::string& text, const MarkerTrial& trial,
                                           const MarkerSet& set, const std::string& file) {
  if (text.rfind("auto:", 0) == 0) {  // auto:N, the N most diverse poses
    std::size_t used = 0;
    long long n = -1;
    try {
      n = std::stoll(text.substr(5), &used);
    } catch (const std::exception&) {
    }
    if (n < 1 || used != text.size() - 5)
      throw pgm::Error("--frames auto:N needs a positive count N, not '" + text + "'");
    return diverse_frames(trial, set, std::size_t(n));
  }
  const auto bad = [&] {
    return pgm::Error("--frames must be A:B, A:B:STEP (0-based, B excluded) or auto:N, not '" +
                      text + "'");
  };
  std::vector<long long> v;
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t colon = std::min(text.find(':', at), text.size());
    const std::string part = text.substr(at, colon - at);
    std::size_t used = 0;
    long long x = -1;
    if (!part.empty()) {
      try {
        x = std::stoll(part, &used);
      } catch (const std::exception&) {
        throw bad();
      }
      if (used != part.size() || x < 0) throw bad();
    }
    v.push_back(x);
    at = colon + 1;
  }
  if (v.size() < 2 || v.size() > 3 || v[0] < 0) throw bad();
  const long long n = static_cast<long long>(trial.num_frames());
  const long long end = v[1] < 0 ? n : std::min(v[1], n), step = v.size() == 3 ? v[2] : 1;
  if (step < 1) throw bad();
  std::vector<std::size_t> frames;
  for (long long f = v[0]; f < end; f += step) frames.push_back(std::size_t(f));
  if (frames.empty())
    throw pgm::Error(file + ": --frames " + text + " selects no frame (the file has " +
                     std::to_string(n) + ")");
  return frames;
}

}  // namespace

RegistrationOptions registration_options(const MethodArgs& a) {
  RegistrationOptions options;
  options.method = method_from_string(a.method);
  options.paper.delta_frac = a.delta_frac;
  options.paper.sigma_frac = a.sigma_frac;
  options.paper.kernel = pgm::message_kernel_from_string(a.kernel);
  options.articulated.marker_offset = a.marker_offset;
  options.articulated.joint_weight = a.joint_weight;
  options.articulated.fit_scale_range = a.scale_range;
  return options;
}

RegisterOutcome register_frame(const RegisterArgs& a) {
  MeshReadOptions mesh_options;
  mesh_options.units = length_unit_from_string(a.mesh_units);
  const TriMesh mesh = read_mesh(a.mesh, mesh_options);
  const std::vector<int> candidates =
      naming(a.mesh, [&] { return vertices_of_groups(mesh, a.mesh_groups); });
  const MarkerSet set =
      a.method.marker_set.empty() ? MarkerSet::cmu41() : MarkerSet::read(a.method.marker_set);
  const auto priors = read_priors(a.priors);

  RegistrationOptions options = registration_options(a.method);
  if (!a.quiet)
    options.progress = [](const std::string& line) { std::cerr << "mocapreg: " << line << "\n"; };
  const Registrar registrar =
      naming(a.priors, [&] { return Registrar(mesh, candidates, set, priors, options); });

  const MarkerTrial trial = read_markers(a.markers);
  std::vector<std::size_t> frames;
  if (!a.frames.empty())
    frames = parse_frame_range(a.frames, trial, set, a.markers);
  else
    frames = {parse_frame(a.frame, trial, set, a.markers)};

  if (a.skeleton.empty() != a.motion.empty())
    throw pgm::Error("--skeleton and --motion go together (the ASF and its AMC)");
  std::optional<Skeleton> skeleton;
  Motion motion;
  if (!a.skeleton.empty()) {
    skeleton = read_asf(a.skeleton);
    motion = read_amc(a.motion, *skeleton);
  }

  std::vector<Registration> results;
  for (std::size_t frame : frames) {
    std::optional<BoneRotations> bones;
    if (skeleton) {
      if (frame >= motion.frames.size())
        throw pgm::Error(a.motion + ": has " + std::to_string(motion.frames.size()) +
                         " frames, but marker frame " + std::to_string(frame) + " was asked for");
      bones = bone_rotations(*skeleton, forward_kinematics(*skeleton, motion.frames[frame]));
    }
    results.push_back(naming(a.markers + " (frame " + std::to_string(frame) + ")", [&] {
      return registrar.run(trial.frame(frame), bones ? &*bones : nullptr);
    }));
  }
  RegisterOutcome out;
  // One vertex per marker over the frames; two frames agree within 0.012 of the height (2 cm).
  out.result = results.size() == 1
                   ? results.front()
                   : fuse_registrations(results, mesh.V, 0.012 * registrar.height());
  RunInfo& info = out.info;
  info.mesh = a.mesh;
  info.markers = a.markers;
  info.priors = a.priors;
  info.marker_set = a.method.marker_set.empty() ? set.name() + " (built-in)" : a.method.marker_set;
  info.skeleton = a.skeleton;
  info.motion = a.motion;
  info.mesh_groups = a.mesh_groups;
  info.frame = int(frames.front());
  info.frames.assign(frames.begin(), frames.end());
  info.frame_choice = !a.frames.empty() ? "range" : a.frame == "auto" ? "auto" : "given";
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
