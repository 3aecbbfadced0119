#pragma once
// The incremental registration of the seed paper, section 3: markers join in steps; each step is
// a pairwise MRF over the markers so far, shaped as the minimum spanning tree grown from CLAV in
// Prim's order with body-tree distances as weights, with
//   unary     log psi(c_k = i) = -d_i^2 / (2 sigma^2), d_i = |x_i - O_k|             (eq. 1)
//   pairwise  log psi(c_k = i, c_l = j) = -(s D^Z_kl - D^X_ij)^2 / (2 delta^2)       (eq. 2)
// where D^Z is the body-tree distance between the markers, s the marker-to-mesh scale and D^X
// the same body-tree path between vertices i and j (a pgm::DistancePotential when the path is a
// straight line, a pgm::SeparablePotential when it runs through connecting markers' vertices).
// Earlier steps' answers are hard evidence; pgm's exact max-product tree BP gives each step's MAP.
// The first step's O_k are the user's priors (one vertex per marker, once per mesh); later O_k
// come from the rotation rule (prior.hpp).

#include <Eigen/Core>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "pgm/pairwise.hpp"
#include "registration/marker_set.hpp"
#include "registration/markers.hpp"
#include "registration/mesh.hpp"
#include "registration/skeleton.hpp"

namespace registration {

enum class Method {
  Paper,        // section 3 exactly as the seed paper describes it
  Articulated,  // the paper's answer refined by an articulated fit (below)
  BodyFit,      // the paper's answer, then the template's segments fitted as one body
};
// "paper", "articulated"; throws pgm::Error otherwise.
Method method_from_string(const std::string& name);
const char* to_string(Method method);

// The articulated method starts from the paper's answer. The trunk is fitted first as one rigid
// body (ICP onto the skin moved out by the marker offset), then it alternates, until no marker
// moves:
//  1. fit the marker set's segments (near-rigid groups such as the forearm, a tree joined at
//     shared markers) as an articulated body: each a rotation (its skeleton bone's when given,
//     else Kabsch) and a translation, all translations by one ICP with the joints held together,
//     the scale searched every round (segment_fit.hpp);
//  2. map every marker back onto the template through its segments' fits: y_k;
//  3. solve the MRF of eq. 1 around y_k (sigma = fit_sigma_frac) and eq. 2 with Euclidean
//     distances between markers that share a segment (delta = fit_delta_frac), on their minimum
//     spanning tree, by exact max-product.
// Its confidence per marker comes from how well its segments fit and how firmly they are held.
struct RegistrationOptions {
  Method method = Method::Articulated;
  double delta_frac = 0.02;       // delta of eq. 2 as a fraction of the mesh height (paper: ~0.02)
  double sigma_frac = 0.02;       // sigma of eq. 1 as a fraction of the mesh height
  double fit_sigma_frac = 0.008;  // articulated: eq. 1 around the fitted points
  double fit_delta_frac = 0.01;   // articulated: eq. 2 within segments
  int max_fit_iterations = 8;
  // Articulated: a group's rigid fit is used only when its markers end within this RMS distance
  // (fraction of the height) of the offset surface.
  double fit_accept_frac = 0.004;
  // Articulated: how far markers sit off the skin along the normal (marker radius plus skin and
  // cloth), metres of the subject.
  double marker_offset = 0.012;
  // Articulated: how strongly a joint marker's two segment maps are pulled to one template point,
  // against one marker's surface fit (1).
  double joint_weight = 1.0;
  // Articulated: the scale is searched within this fraction of step 1's estimate (0: kept).
  double fit_scale_range = 0.08;
  pgm::MessageKernel kernel = pgm::MessageKernel::Auto;
  std::function<void(const std::string&)> progress;  // one line per step, when set
};

// Placements whose confidence is below this should not be trusted (RESULT.json "trusted").
inline constexpr double kTrustedConfidence = 0.5;

struct PlacedMarker {
  std::string name;
  int vertex = -1;                                     // mesh vertex (the file's 0-based numbering)
  int prior_vertex = -1;                               // the O_k vertex the step started from
  int step = 0;                                        // 1-based
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // the vertex, metres
  double confidence = -1.0;    // 0-1 (articulated method), -1 when not computed
  double fit_residual = -1.0;  // articulated: |V[vertex] - y_k| in metres, -1 when not computed
  double spread = -1.0;        // fused frames: median distance of the frames' vertices (metres)
  int frames = 1;              // frames that placed the marker
};

struct StepReport {
  std::vector<std::string> markers;  // the markers this step placed
  std::size_t edges = 0;             // MRF edges (those between two earlier markers are left out)
  // Candidate states of this step's markers before and after dropping those that provably
  // cannot be in the MAP (map_solver.hpp).
  std::size_t states_kept = 0, states_total = 0;
  double seconds = 0.0;
  std::map<std::string, std::size_t> kernels;  // message kernel -> messages
};

struct Registration {
  std::vector<PlacedMarker> markers;  // in the order they were placed
  std::vector<std::string> missing;   // marker-set markers absent from the frame
  std::vector<std::string> ignored;   // frame markers the marker set does not name
  double height = 0.0;                // candidate vertices' extent, metres
  double scale = 1.0;                 // s: mesh length per marker length
  double sigma = 0.0, delta = 0.0;    // metres
  std::vector<StepReport> steps;
  Method method = Method::Paper;
  int fit_iterations = 0;    // articulated: rounds of fit and inference
  double fit_seconds = 0.0;  // articulated: time of those rounds
  double seconds = 0.0;
  const PlacedMarker* find(const std::string& name) const;  // or nullptr
};

// The rotation (rest -> frame) of every bone of a posed skeleton, by bone name, in the
// skeleton's frame: the rotation rule's M_p for a part, and a segment's turn in the articulated
// method. Assumes the skeleton's rest pose and the mesh share their axes.
using BoneRotations = std::map<std::string, Eigen::Matrix3d>;
BoneRotations bone_rotations(const Skeleton& skeleton, const Pose& pose);
// bones[bone]; throws pgm::Error naming `user` (e.g. "part pelvis") when `bone` is empty or absent.
const Eigen::Matrix3d& bone_rotation(const BoneRotations& bones, const std::string& bone,
                                     const std::string& user);

class Registrar {
 public:
  // `candidates`: the vertices markers may land on (e.g. vertices_of_groups), distinct. `priors`:
  // marker name -> vertex for the first step. Throws pgm::Error naming an unknown marker, a vertex
  // that is out of range or not a candidate, fewer than three priors, or a bad option.
  Registrar(const TriMesh& mesh, std::vector<int> candidates, MarkerSet set,
            std::map<std::string, int> priors, RegistrationOptions options = {});

  // Registers one frame. `bones` (optional): bone_rotations for this frame. Throws pgm::Error
  // when fewer than three prior markers are present in the frame, or when `bones` lacks the bone
  // of a part or a segment.
  Registration run(const MarkerFrame& frame, const BoneRotations* bones = nullptr) const;

  const MarkerSet& marker_set() const { return set_; }
  const RegistrationOptions& options() const { return options_; }
  double height() const { return height_; }

 private:
  struct FrameState;
  Registration run_paper(const MarkerFrame& frame, const BoneRotations* bones) const;
  void refine(const MarkerFrame& frame, const BoneRotations* bones,
              Registration& result) const;                                 // articulated_fit.cpp
  void fit_subject(const MarkerFrame& frame, Registration& result) const;  // bodyfit/
  Eigen::Vector3d estimate_prior(FrameState& st, int marker) const;
  Eigen::Matrix3d part_rotation(FrameState& st, int part) const;

  Eigen::MatrixX3d V_;
  std::vector<int> candidates_;
  Eigen::MatrixX3d P_, N_;            // the candidates' positions and unit normals, one row each
  std::vector<int> state_of_vertex_;  // -1 off the candidates
  VertexIndex index_;
  MarkerSet set_;
  std::map<int, int> priors_;  // marker index -> vertex
  RegistrationOptions options_;
  double height_ = 0.0;
};

}  // namespace registration
