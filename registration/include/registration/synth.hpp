#pragma once
// A generated human body with ground truth, for the registration demo and its tests.
//
// The project cannot ship other people's meshes or motion capture, so it makes its own: a smooth,
// closed T-pose template (Y up, +Z front, the subject's left at +X, feet on y = 0, metres), a CMU
// skeleton in the same frame, skin weights, a body-part label per vertex and the true vertex of
// each of the 41 CMU markers. Posing the body by linear blend skinning and putting markers off
// the posed skin gives marker frames whose correct registration is known.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "registration/markers.hpp"
#include "registration/mesh.hpp"
#include "registration/skeleton.hpp"

namespace registration::synth {

// Body parts of the generated body, for the accuracy per part (evaluate.hpp, `mocapreg demo`).
enum class BodyPart {
  Head,
  Torso,
  Pelvis,
  LeftUpperArm,
  LeftForearm,
  LeftHand,
  RightUpperArm,
  RightForearm,
  RightHand,
  LeftThigh,
  LeftShank,
  LeftFoot,
  RightThigh,
  RightShank,
  RightFoot,
};
inline constexpr int kNumBodyParts = 15;
// "head", "torso", "pelvis", "left_upper_arm", ..., "right_foot".
const std::string& part_name(BodyPart part);

// The 41 CMU markers in their usual order (LFHD RFHD LBHD RBHD C7 T10 CLAV STRN RBAC LSHO ...).
const std::vector<std::string>& cmu41_marker_names();
// The markers given rough priors for step 1 of the registration (seed paper, section 3.3):
// CLAV STRN C7 T10 LFWT RFWT LBWT RBWT LSHO RSHO LFHD RFHD LELB RELB LKNE RKNE.
const std::vector<std::string>& default_prior_markers();

struct BodyOptions {
  double height = 1.75;         // metres, top of the head to the soles
  int target_vertices = 24000;  // the mesh has this many vertices within a few per cent
};

struct SyntheticBody {
  double height = 0.0;
  TriMesh mesh;       // the T-pose template, closed and outward oriented
  Skeleton skeleton;  // CMU bone names and dofs; metres (metres_per_unit = 1)
  MotionFrame rest;   // the frame that poses the skeleton onto the template (root at the pelvis)
  // Linear blend skin weights: per vertex up to 4 (bone, weight) pairs; unused slots have bone -1
  // and weight 0. Weights are non-negative and sum to 1.
  Eigen::MatrixX4i skin_bone;
  Eigen::MatrixX4d skin_weight;
  std::vector<BodyPart> part;                // per vertex
  std::map<std::string, int> marker_vertex;  // the true vertex of each CMU marker (0-based)
};

// Generates the body. The shape does not depend on `height`: a taller body is the same body
// scaled. Deterministic, and the same for any number of OpenMP threads. Throws pgm::Error for a
// height outside 0.5-3 m or a vertex target outside 1,000-500,000.
SyntheticBody make_body(const BodyOptions& options = {});

// Named poses: "rest" (the T-pose), "arms_raised", "arms_down", "walk" (mid-stride) and "crouch".
// Throws pgm::Error naming an unknown pose.
const std::vector<std::string>& pose_names();
MotionFrame named_pose(const SyntheticBody& body, const std::string& name);
// One gait cycle in `n_frames` frames (n_frames >= 1): legs and arms swinging in opposition, the
// pelvis moving forward (+Z) about 1.4 m per cycle for a 1.75 m body and bobbing.
std::vector<MotionFrame> walk_cycle(const SyntheticBody& body, int n_frames);

// Template vertices moved by linear blend skinning with forward_kinematics: a vertex v moves to
// sum_b w_b (start_b + R_b (v - rest start_b)). At body.rest this is the template.
Eigen::MatrixX3d pose_vertices(const SyntheticBody& body, const MotionFrame& frame);
// The posed mesh (same faces); its normals are vertex_normals(posed_mesh(...)).
TriMesh posed_mesh(const SyntheticBody& body, const MotionFrame& frame);

// The transform from the body frame (Y up) to a lab frame with Z up as in Vicon/C3D, turned by
// `yaw_degrees` about the lab's Z and moved by `translation` (metres).
Eigen::Isometry3d lab_transform(double yaw_degrees = 30.0,
                                const Eigen::Vector3d& translation = Eigen::Vector3d(0.4, -0.25,
                                                                                     0.0));

struct FrameOptions {
  double marker_offset = 0.012;   // marker radius 7 mm plus skin and cloth, along the normal
  double noise_sd = 0.001;        // Gaussian noise per coordinate, metres
  std::vector<std::string> drop;  // markers reported missing (invalid, position zero)
  Eigen::Isometry3d lab = lab_transform();  // body frame -> lab frame
  unsigned seed = 1;                        // noise seed; make_trial adds the frame index
};

// The 41 CMU markers for one posed frame, in the lab frame: each at its posed true vertex plus
// the posed normal times marker_offset, plus noise. Throws pgm::Error naming a dropped marker
// that is not a CMU marker, or for a negative offset or noise.
MarkerFrame make_frame(const SyntheticBody& body, const MotionFrame& frame,
                       const FrameOptions& options = {});
// Several frames as a trial (labels "<subject>:<marker>"), ready for write_c3d.
MarkerTrial make_trial(const SyntheticBody& body, const std::vector<MotionFrame>& frames,
                       const FrameOptions& options = {}, double frame_rate = 120.0,
                       const std::string& subject = "synth");

// For each marker a template vertex between min_error and max_error (metres, Euclidean) from its
// true vertex, on the same body part where one is that far, as a person clicking on the mesh
// would give. Throws pgm::Error for an unknown marker, a bad range, or no vertex in the band.
std::map<std::string, int> rough_priors(
    const SyntheticBody& body, const std::vector<std::string>& markers = default_prior_markers(),
    double min_error = 0.010, double max_error = 0.030, unsigned seed = 1);

// A whole demo case: the body, a walking trial of its markers, the skeleton's motion, and priors.
struct CaseOptions {
  BodyOptions body;
  int frames = 120;  // one gait cycle at 120 Hz
  FrameOptions frame;
  std::vector<std::string> prior_markers = default_prior_markers();
  double prior_min_error = 0.010;
  double prior_max_error = 0.030;
  unsigned prior_seed = 1;
};
struct Case {
  SyntheticBody body;
  Motion motion;      // the skeleton's motion (metres, degrees)
  MarkerTrial trial;  // the markers of every motion frame, lab frame
  std::map<std::string, int> priors;
  Eigen::Isometry3d lab = Eigen::Isometry3d::Identity();  // body frame -> lab frame
};
Case make_case(const CaseOptions& options = {});

// Writes the case to `dir` (created if needed): body.obj, trial.c3d (millimetres), truth.json
// (marker -> vertex, the part of every vertex, the lab transform), priors.json
// ({"CLAV": 1234, ...}, 0-based vertex indices), skeleton.asf and motion.amc. Each file is written
// atomically.
void write_case(const std::filesystem::path& dir, const Case& demo);

}  // namespace registration::synth
