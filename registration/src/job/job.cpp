#include "registration/job.hpp"

#include <chrono>
#include <cstdio>
#include <optional>

#include "pgm/error.hpp"
#include "registration/frame_choice.hpp"
#include "registration/fusion.hpp"
#include "registration/mesh_priors.hpp"
#include "registration/skeleton.hpp"

namespace registration {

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

std::vector<std::size_t> chosen_frames(const RegistrationRequest& r, const MarkerTrial& trial,
                                       const MarkerSet& set) {
  if (!r.frames.empty()) return parse_frame_range(r.frames, trial, set, r.markers);
  return {parse_frame(r.frame, trial, set, r.markers)};
}

// The skeleton's bone rotations for every frame, or nothing without a skeleton.
std::vector<std::optional<BoneRotations>> frame_bones(const RegistrationRequest& r,
                                                      const std::vector<std::size_t>& frames) {
  if (r.skeleton.empty() != r.motion.empty())
    throw pgm::Error("--skeleton and --motion go together (the ASF and its AMC)");
  std::vector<std::optional<BoneRotations>> out(frames.size());
  if (r.skeleton.empty()) return out;
  const Skeleton skeleton = read_asf(r.skeleton);
  const Motion motion = read_amc(r.motion, skeleton);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (frames[i] >= motion.frames.size())
      throw pgm::Error(r.motion + ": has " + std::to_string(motion.frames.size()) +
                       " frames, but marker frame " + std::to_string(frames[i]) + " was asked for");
    out[i] = bone_rotations(skeleton, forward_kinematics(skeleton, motion.frames[frames[i]]));
  }
  return out;
}

RunInfo run_info(const RegistrationRequest& r, const MarkerSet& set, const TriMesh& mesh,
                 const std::vector<std::size_t>& frames) {
  RunInfo info;
  info.mesh = r.mesh;
  info.markers = r.markers;
  info.priors = r.priors.empty() ? "proposed from the mesh" : r.priors;
  info.marker_set = r.marker_set.empty() ? set.name() + " (built-in)" : r.marker_set;
  info.skeleton = r.skeleton;
  info.motion = r.motion;
  info.mesh_groups = r.mesh_groups;
  info.frame = int(frames.front());
  info.frames.assign(frames.begin(), frames.end());
  info.frame_choice = !r.frames.empty() ? "range" : r.frame == "auto" ? "auto" : "given";
  info.metres_per_unit = metres_per_unit(mesh.file_unit);
  info.units = to_string(mesh.file_unit);
  return info;
}

std::string seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", s);
  return text;
}

}  // namespace

PreparedMesh prepare_mesh(const RegistrationRequest& r) {
  PreparedMesh out;
  MeshReadOptions mesh_options;
  mesh_options.units = r.mesh_units;
  out.mesh = read_mesh(r.mesh, mesh_options);
  out.candidates = naming(r.mesh, [&] { return vertices_of_groups(out.mesh, r.mesh_groups); });
  if (r.priors.empty()) {
    out.proposal = naming(r.mesh, [&] { return propose_priors(out.mesh, out.candidates); });
  } else if (wants_mesh_places(r.options)) {
    try {  // places are a help, not a need: a mesh the rules do not read goes without
      out.proposal = propose_priors(out.mesh, out.candidates);
    } catch (const pgm::Error& e) {
      out.no_proposal = std::string("priors from the mesh: none (") + e.what() + ")";
    }
  }
  return out;
}

TrialRegistration register_trial(const RegistrationRequest& r) {
  validate(r.options);  // before the mesh is read
  return register_trial(r, prepare_mesh(r));
}

TrialRegistration register_trial(const RegistrationRequest& r, const PreparedMesh& prepared) {
  validate(r.options);
  if (r.priors.empty() && !prepared.proposal)
    throw pgm::Error(r.mesh + ": no priors given and none proposed from the mesh" +
                     (prepared.no_proposal.empty() ? "" : " (" + prepared.no_proposal + ")"));
  TrialRegistration out;
  out.mesh = prepared.mesh;
  const std::vector<int>& candidates = prepared.candidates;
  const MarkerSet set = r.marker_set.empty() ? MarkerSet::cmu41() : MarkerSet::read(r.marker_set);
  // The trial first: a bad one is refused before any progress is said.
  const MarkerTrial trial = read_markers(r.markers);
  const std::vector<std::size_t> frames = chosen_frames(r, trial, set);
  const std::vector<std::optional<BoneRotations>> bones = frame_bones(r, frames);
  // Without a priors file, the priors the mesh itself suggests (mesh_priors.hpp).
  const std::map<std::string, int> priors =
      r.priors.empty() ? step_priors(*prepared.proposal) : read_priors(r.priors);
  // The body fit's places from the prepared proposal, decided here so that the Registrar does not
  // propose again (a batch prepares each mesh once); said once the Registrar has taken the priors.
  RegistrationOptions options = r.options;
  std::string places_note;
  if (wants_mesh_places(options) && (prepared.proposal || !prepared.no_proposal.empty())) {
    const CompletedPriors completed =
        prepared.proposal
            ? complete_priors_from(out.mesh, *prepared.proposal, priors, set.markers())
            : CompletedPriors{{}, prepared.no_proposal};
    options.bodyfit.places = completed.added;
    options.bodyfit.mesh_places = !completed.added.empty();
    places_note = r.priors.empty() ? ", and " + std::to_string(completed.added.size()) + " places"
                                   : completed.note;
  }
  const std::string priors_source = r.priors.empty() ? r.mesh + " (proposed priors)" : r.priors;
  const Registrar registrar =
      naming(priors_source, [&] { return Registrar(out.mesh, candidates, set, priors, options); });
  if (r.options.progress) {
    if (r.priors.empty())
      r.options.progress("no --priors: the paper's " + std::to_string(priors.size()) +
                         " proposed from the mesh (mocapreg priors)" + places_note);
    else if (!places_note.empty())
      r.options.progress(places_note);
  }
  std::vector<Registration> results;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (r.options.progress && frames.size() > 1) {
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::string line = "frame " + std::to_string(i + 1) + " of " + std::to_string(frames.size()) +
                         ", " + seconds(elapsed) + " s";
      if (i > 0)
        line += ", about " + seconds(elapsed / double(i) * double(frames.size() - i)) + " s left";
      r.options.progress(line);
    }
    results.push_back(naming(r.markers + " (frame " + std::to_string(frames[i]) + ")", [&] {
      return registrar.run(trial.frame(frames[i]), bones[i] ? &*bones[i] : nullptr);
    }));
  }
  // One vertex per marker over the frames.
  out.result = results.size() == 1
                   ? results.front()
                   : fuse_registrations(results, out.mesh.V, kFusionAgreement * registrar.height());
  if (results.size() > 1) out.frames = std::move(results);
  out.info = run_info(r, set, out.mesh, frames);
  return out;
}

}  // namespace registration
