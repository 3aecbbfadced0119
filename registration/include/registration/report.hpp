#pragma once
// A registration as one self-contained HTML page that opens offline (the viewer and three.js are
// inlined): the mesh to rotate and zoom, the found vertices as spheres coloured by confidence
// (trusted, not trusted, none), the priors, the markers after the fit with a line to their
// vertex, the true vertices where a truth is given, and a table of the markers (vertex, step,
// confidence, error); hovering a sphere or clicking a row shows that marker.

#include <Eigen/Core>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "registration/mesh.hpp"
#include "registration/registration.hpp"
#include "registration/result_io.hpp"

namespace registration {

struct ReportMarker {
  std::string name;
  int vertex = -1, prior_vertex = -1, step = 0;  // prior_vertex -1: none
  double confidence = -1.0;                      // -1: none
  int truth_vertex = -1;                         // -1: no truth for it
  // The marker after the fit, on the mesh (metres); NaN where the method gives none.
  Eigen::Vector3d fitted = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
};

// One frame of several, for the page's frame slider: what that frame alone placed.
struct ReportFrame {
  std::string label;
  std::vector<ReportMarker> markers;
};

struct Report {
  std::string title;
  std::string method;
  std::vector<ReportMarker> markers;  // the answer (several frames: fused)
  std::vector<std::string> missing;
  std::vector<std::string> mesh_groups;  // the face groups drawn (the candidates'); empty: all
  std::vector<ReportFrame> frames;       // several frames: each one's, for the slider
};

// From a registration or a RESULT.json, with the true vertices (marker -> vertex) when known.
Report make_report(const Registration& result, std::string title,
                   const std::map<std::string, int>* truth = nullptr);
Report make_report(const ResultFile& result, std::string title,
                   const std::map<std::string, int>* truth = nullptr);
// Adds each frame's own placements (register_trial's `frames`) for the frame slider.
void add_frames(Report& report, const std::vector<Registration>& frames,
                const std::vector<std::size_t>& frame_numbers);

// Whether this build has the report's page (it needs Node.js and web/node_modules to build).
bool report_available();
// Throws pgm::Error naming `path` and saying what to install when the build has no report page:
// for a tool to say so before it does the work the page is for.
void require_report(const std::filesystem::path& path);

// Writes the page (to a temporary file, then renamed). Throws pgm::Error naming the file when a
// marker's vertex is not a vertex of `mesh`, or when the build has no report page.
void write_report(const std::filesystem::path& path, const TriMesh& mesh, const Report& report);

}  // namespace registration
