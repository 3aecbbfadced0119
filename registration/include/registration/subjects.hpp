#pragma once
// An evaluation on subjects the project did not make: MakeHuman's base.obj shaped by its targets
// and posed by its own rig (makehuman.hpp), markers put on anatomical landmark vertices, and the
// real CMU trials. Everything is registered onto the unshaped base.obj, where the truth of a
// marker is its landmark vertex.
//
// Cases come in two halves: parameters of the method are chosen on the development half only;
// the test half (other subjects, other poses, other random draws) is what is reported.

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "registration/makehuman.hpp"
#include "registration/markers.hpp"
#include "registration/mesh.hpp"
#include "registration/registrar.hpp"

namespace registration {

// The CMU 41 markers' landmark vertices on base.obj, found by rules on its surface and
// MakeHuman's joints (the anatomy of each is written next to its rule in landmarks.cpp, after
// CMU's marker guide). `body`: the candidate vertices (group "body").
struct Landmark {
  std::string marker;
  int vertex = -1;
  std::string anatomy;
};
std::vector<Landmark> cmu41_landmarks(const Eigen::MatrixX3d& V, const std::vector<int>& body,
                                      const MakeHumanRig& rig);

// The shared data the evaluation reads: base.obj (decimetres), its body group, MakeHuman's rig
// and targets, the landmarks. Throws pgm::Error naming a missing file.
struct BaseBody {
  TriMesh mesh;           // all of base.obj, metres
  std::vector<int> body;  // vertices of group "body"
  TriMesh body_faces;     // base.obj's vertices with only the body's faces (for skin normals)
  MakeHumanRig rig;
  std::map<std::string, ShapeTarget> targets;  // by file stem
  std::vector<Landmark> landmarks;
  std::map<std::string, int> landmark_vertices() const;
};
BaseBody load_base_body(const std::filesystem::path& data_dir);  // the ../shared/data folder

enum class Half { Development, Test };
const char* to_string(Half half);  // "dev", "test"

// One subject: a combination of targets.
struct SubjectSpec {
  std::string name;
  std::vector<std::pair<std::string, double>> targets;  // target file stem, weight
};
struct PoseSpec {
  std::string name;
  BodyPose pose;
};
// base.obj's vertices shaped by a subject's targets (full numbering, metres). Throws
// std::out_of_range for a target the base body has not read.
Eigen::MatrixX3d shaped_vertices(const BaseBody& base, const SubjectSpec& subject);
// The subjects and poses of a half (they share none with the other half).
std::vector<SubjectSpec> subjects(Half half);
std::vector<PoseSpec> poses(Half half);

// How markers are put on a posed subject.
struct MarkerPlacement {
  double offset_min = 0.008, offset_max = 0.014;  // metres off the skin along the normal
  double noise = 0.002;                           // metres, per coordinate (Gaussian)
  int max_missing = 2;                            // up to this many markers dropped per frame
  unsigned seed = 1;
};

// A frame of markers on V (posed vertices, full numbering) at the landmarks, in a Z-up lab frame
// (metres) with a random yaw and translation and the labels in random order; truth: marker ->
// template vertex. The offsets off the skin are drawn per marker from placement.seed only, so
// the frames of one subject share them; noise, missing markers and the lab from `frame_seed`.
struct SubjectFrame {
  MarkerFrame frame;
  std::map<std::string, int> truth;
};
SubjectFrame place_markers(const Eigen::MatrixX3d& V, const TriMesh& topology,
                           const std::vector<Landmark>& landmarks, const MarkerPlacement& placement,
                           unsigned frame_seed);

// Rough step-1 priors as a person clicks them: for each named marker, a body vertex 10-30 mm
// from its landmark (deterministic in `seed`).
std::map<std::string, int> rough_priors(const BaseBody& base, const std::vector<std::string>& names,
                                        unsigned seed);
// The mesh's proposals (mesh_priors.hpp) for the markers suite_prior_markers lacks, each moved as
// rough_priors moves a click: the places a template whose landmark rules miss would give.
std::map<std::string, int> rough_places(const BaseBody& base, unsigned seed);
// CLAV STRN C7 T10 LFWT RFWT LSHO RSHO LFHD LKNE RKNE.
const std::vector<std::string>& suite_prior_markers();
// Where the suite's step-1 priors come from: rough_priors of suite_prior_markers (a person's
// clicks), the same markers as the mesh proposes them (mesh_priors.hpp), or every marker's
// landmark vertex. Either way the body fit completes them with the mesh's proposals for the
// markers they do not name (complete_priors), which on base.obj, whose landmark rules the
// proposals follow, lie near the landmarks. RoughAtlas moves those 10-30 mm as well: what a
// template whose rules miss gives. Diagnostics, not results: under Truth the body fit is also
// held to every true vertex; under TruthStarts only the 11 suite markers hold it, so the fit
// starts from exact answers but finds its own (what the fit does by itself, apart from its
// starts).
enum class SuitePriors { Rough, Proposed, Truth, TruthStarts, RoughAtlas };
// "rough", "proposed", "truth", "truth-starts", "rough-atlas"
SuitePriors suite_priors_from_string(const std::string& name);
std::map<std::string, int> suite_priors(const BaseBody& base, SuitePriors source, unsigned seed);

// A walking cycle sampled at phase k / n (a pose of neither half's list).
BodyPose walking_pose(int k, int n);

// The suite: per case, the registration's errors against the truth (mm on base.obj).
struct SuiteOptions {
  Half half = Half::Test;
  RegistrationOptions registration;
  int trial_frames = 10;  // frames of the fused walking trial per subject (0: none)
  SuitePriors priors = SuitePriors::Rough;
  std::function<void(const std::string&)> progress;
};
struct CaseErrors {
  std::string name;                  // e.g. "shaped/dev-male/walk"
  std::vector<std::string> markers;  // placed markers with a truth
  std::vector<double> errors_mm;     // their errors
  std::vector<double> confidence;    // the same markers' confidences (-1: none)
  std::size_t missing = 0;           // markers the truth names that were not placed
  std::size_t frames = 1;            // frames registered for it
  double seconds = 0.0;              // for all of them
};
struct SuiteReport {
  std::vector<CaseErrors> shaped;  // one per subject and pose, frame by frame
  std::vector<CaseErrors> trials;  // one per subject: trial_frames walking frames, fused
  CaseErrors own_rest;             // base.obj itself in its rest pose
};
SuiteReport run_subject_suite(const BaseBody& base, const SuiteOptions& options);

// The shared CMU trials (data_dir/mocap/*.c3d) onto base.obj from rough priors: errors against
// the landmarks (the subject is another person, so a few cm is the landmark's own uncertainty),
// and the spread of each marker's vertex over frames spread evenly through the trial.
struct RealTrialReport {
  std::string trial;         // file name
  CaseErrors first, chosen;  // frame 0, and the least-flexion frame
  // The same frames against own_share_landmarks.
  CaseErrors first_own, chosen_own;
  std::size_t chosen_frame = 0;
  std::vector<double> spread_mm;  // per marker: median distance to its medoid vertex
};
// A real frame's landmarks: base.landmark_vertices(), except for the markers CMU's guide places
// only somewhere along a segment ("lateral thigh": THI, SHN, UPA, FRM). CMU's subjects wear those
// at heights of their own (02_05's right thigh marker 52% of the way from the hip to the knee, the
// rule's landmark at 32%), so each is moved along the template's bone to the frame's own share
// of the way between the segment's ends: the hip centre from the waist markers (Harrington), the
// knee, ankle, shoulder and elbow markers and the wrist bar's midpoint, measured from the frame's
// markers alone (not from a registration) and on the template from the landmarks. The share is
// kept within 5-95%; a marker whose ends are missing keeps its landmark. A proxy, not a truth:
// on the development half's shaped subjects, standing to reaching, it lies within 46 mm of the
// true vertex (median 0); in a crouch, where the hip centre from the waist markers is 5-8 cm
// off, up to 77 mm.
std::map<std::string, int> own_share_landmarks(const BaseBody& base, const MarkerFrame& frame);

std::vector<RealTrialReport> run_real_trials(const BaseBody& base,
                                             const std::filesystem::path& data_dir,
                                             const SuiteOptions& options);

}  // namespace registration
