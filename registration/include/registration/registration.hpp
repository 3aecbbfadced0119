#pragma once
// One frame's registration, as every method returns it (paper.hpp, articulated.hpp, bodyfit.hpp):
// where each
// marker landed on the mesh, and what the method did to get there.

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace registration {

enum class Method {
  Auto,         // the default: Articulated when the frame comes with bone rotations, else BodyFit
  Paper,        // the seed paper's incremental method, section 3 (paper.hpp)
  Articulated,  // the paper's answer refined by an articulated fit, with a skeleton
                // (articulated.hpp)
  BodyFit,      // the paper's answer, then the template fitted as a jointed body (bodyfit.hpp)
};
// "auto", "paper", "articulated", "bodyfit"; throws pgm::Error otherwise.
Method method_from_string(const std::string& name);
const char* to_string(Method method);

// Receives one line per step of a method.
using Progress = std::function<void(const std::string&)>;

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
  // Body fit and articulated: the marker after the fit, y_k on the mesh (metres); NaN otherwise.
  Eigen::Vector3d fitted = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  double spread = -1.0;  // fused frames: median distance of the frames' vertices (metres)
  int frames = 1;        // frames that placed the marker
};

struct StepReport {
  std::vector<std::string> markers;  // the markers this step placed
  std::size_t edges = 0;             // MRF edges (those between two earlier markers are left out)
  // Candidate states of this step's markers before and after dropping those that provably
  // cannot be in the MAP (mrf/map_solver.hpp).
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
  Method method = Method::Paper;  // the method that ran (never Auto)
  int fit_iterations = 0;         // articulated: rounds of fit and inference
  double fit_seconds = 0.0;       // articulated: time of those rounds
  double seconds = 0.0;
  const PlacedMarker* find(const std::string& name) const;  // or nullptr
};

}  // namespace registration
