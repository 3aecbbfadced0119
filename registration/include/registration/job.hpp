#pragma once
// One registration job, as `mocapreg register` runs it and a batch or the bindings would: read
// the mesh and its groups, the marker set, the priors and the marker trial; choose the frames;
// pose the skeleton for each; register every frame and fuse them.

#include <optional>
#include <string>
#include <vector>

#include "registration/mesh.hpp"
#include "registration/mesh_priors.hpp"
#include "registration/registrar.hpp"
#include "registration/result_io.hpp"

namespace registration {

struct RegistrationRequest {
  std::string mesh;  // mesh file (OBJ, PLY, glTF, FBX, ...)
  LengthUnit mesh_units = LengthUnit::Auto;
  std::vector<std::string> mesh_groups;  // face groups markers may land on (none: all)
  std::string markers;                   // marker file (C3D, TRC, CSV)
  std::string priors;                    // priors.json (result_io.hpp); empty: proposed from
                                         // the mesh (mesh_priors.hpp)
  std::string marker_set;                // a marker set file; empty: the built-in CMU41
  std::string skeleton, motion;          // ASF and its AMC, frame-aligned with the markers; both
                                         // or neither
  std::string frame = "auto";            // parse_frame (frame_choice.hpp)
  std::string frames;                    // parse_frame_range, fused; overrides `frame` when set
  RegistrationOptions options;
};

// Two frames' vertices for a marker agree when they are within this fraction of the height
// (2 cm on a 1.75 m body): fuse_registrations' `agree`.
inline constexpr double kFusionAgreement = 0.012;

struct TrialRegistration {
  Registration result;               // the frame's, or the frames' fused
  std::vector<Registration> frames;  // several frames: each one's own (in info.frames' order)
  RunInfo info;                      // what RESULT.json records about the run
  TriMesh mesh;                      // as read
};

// What a registration reads and proposes from its mesh alone: kept, it registers many trials on
// one mesh (a batch) without reading the mesh or proposing from it again for each.
struct PreparedMesh {
  TriMesh mesh;                 // as read
  std::vector<int> candidates;  // the vertices of the mesh groups
  // The mesh's proposal (mesh_priors.hpp), where the request needs one: for the priors it lacks,
  // or for the body fit's places. Where one was needed for places only and the mesh gave none,
  // `no_proposal` says why.
  std::optional<PriorProposal> proposal;
  std::string no_proposal;
};
// Reads the request's mesh and its groups, and proposes from it where the request needs that.
// Throws as register_trial does for the mesh (a request without priors: for the proposal too).
PreparedMesh prepare_mesh(const RegistrationRequest& request);

// Runs the request. Throws pgm::Error for a bad option, and pgm::Error or pgm::ParseError naming
// the file at fault for bad input.
TrialRegistration register_trial(const RegistrationRequest& request);
// The same on a mesh already prepared from the request's mesh, groups and units (prepare_mesh of
// this request or of one with the same mesh and method options). Throws pgm::Error where the
// request has no priors and the prepared mesh no proposal.
TrialRegistration register_trial(const RegistrationRequest& request, const PreparedMesh& mesh);

}  // namespace registration
