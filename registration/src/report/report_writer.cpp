// The HTML report (report.hpp): the page built from web/src at build time
// (cmake/embed_report.cmake) with the report's data put in as JSON.

#include <cmath>
#include <nlohmann/json.hpp>
#include <string_view>

#include "pgm/error.hpp"
#include "pgm/io/atomic_file.hpp"
#include "registration/report.hpp"

namespace registration {
namespace detail {
std::string_view report_template();  // generated: report_template.cpp
}

namespace {

using json = nlohmann::json;

// 0.1 mm is finer than any marker placement and keeps the page small.
double rounded(double metres) {
  return std::round(metres * 1e4) / 1e4;
}

json point(const Eigen::Vector3d& p) {
  return {rounded(p.x()), rounded(p.y()), rounded(p.z())};
}

json point(const TriMesh& mesh, int vertex) {
  return point(Eigen::Vector3d(mesh.V.row(vertex).transpose()));
}

std::vector<ReportMarker> with_truth(std::vector<ReportMarker> markers,
                                     const std::map<std::string, int>* truth) {
  if (truth)
    for (ReportMarker& m : markers)
      if (const auto it = truth->find(m.name); it != truth->end()) m.truth_vertex = it->second;
  return markers;
}

ReportMarker as_report(const PlacedMarker& p) {
  return {p.name, p.vertex, p.prior_vertex, p.step, p.confidence, -1, p.fitted};
}

std::vector<ReportMarker> as_report(const ResultMarkers& m,
                                    const std::map<std::string, int>* truth) {
  const auto get = [](const auto& map, const std::string& name, auto fallback) {
    const auto it = map.find(name);
    return it == map.end() ? fallback : it->second;
  };
  std::vector<ReportMarker> out;
  for (const auto& [name, vertex] : m.vertex)
    out.push_back({name, vertex, get(m.prior_vertex, name, -1), get(m.step, name, 0),
                   get(m.confidence, name, -1.0), -1, get(m.fitted, name, ReportMarker{}.fitted)});
  return with_truth(std::move(out), truth);
}

}  // namespace

Report make_report(const Registration& result, std::string title,
                   const std::map<std::string, int>* truth) {
  Report r;
  r.title = std::move(title);
  r.method = to_string(result.method);
  r.missing = result.missing;
  for (const PlacedMarker& p : result.markers) r.markers.push_back(as_report(p));
  r.markers = with_truth(std::move(r.markers), truth);
  return r;
}

Report make_report(const ResultFile& result, std::string title,
                   const std::map<std::string, int>* truth) {
  Report r;
  r.title = std::move(title);
  r.method = result.method;
  r.missing = result.missing;
  r.mesh_groups = result.mesh_groups;
  r.markers = as_report(result, truth);
  for (const ResultFrame& f : result.frames)
    r.frames.push_back({"frame " + std::to_string(f.frame), as_report(f.markers, truth)});
  return r;
}

void add_frames(Report& report, const std::vector<Registration>& frames,
                const std::vector<std::size_t>& frame_numbers) {
  for (std::size_t k = 0; k < frames.size(); ++k) {
    ReportFrame f;
    f.label = "frame " + std::to_string(k < frame_numbers.size() ? frame_numbers[k] : k);
    for (const PlacedMarker& p : frames[k].markers) f.markers.push_back(as_report(p));
    report.frames.push_back(std::move(f));
  }
}

bool report_available() {
  return !detail::report_template().empty();
}

void require_report(const std::filesystem::path& path) {
  if (!report_available())
    throw pgm::Error(path.string() +
                     ": this build has no HTML report (it needs Node.js and web/node_modules: "
                     "run scripts/install-deps, then build again)");
}

void write_report(const std::filesystem::path& path, const TriMesh& mesh, const Report& report) {
  require_report(path);
  const std::string_view page = detail::report_template();
  const auto check = [&](int vertex, const std::string& name) {
    if (vertex < 0 || vertex >= mesh.num_vertices())
      throw pgm::Error(path.string() + ": marker " + name + " is on vertex " +
                       std::to_string(vertex) + ", which the mesh (" +
                       std::to_string(mesh.num_vertices()) + " vertices) does not have");
  };
  json positions = json::array(), faces = json::array();
  for (Eigen::Index v = 0; v < mesh.num_vertices(); ++v)
    for (int d = 0; d < 3; ++d) positions.push_back(rounded(mesh.V(v, d)));
  // Only the named groups' faces: a mesh's other groups (clothes, helper geometry) would hide it.
  std::vector<char> drawn_group(mesh.group_names.size(), report.mesh_groups.empty());
  for (std::size_t g = 0; g < mesh.group_names.size(); ++g)
    for (const std::string& name : report.mesh_groups)
      drawn_group[g] |= mesh.group_names[g] == name;
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    const bool grouped = std::size_t(f) < mesh.group_of_face.size();
    if (grouped && !drawn_group[std::size_t(mesh.group_of_face[std::size_t(f)])]) continue;
    for (int d = 0; d < 3; ++d) faces.push_back(mesh.F(f, d));
  }
  json markers = json::array();
  for (const ReportMarker& m : report.markers) {
    check(m.vertex, m.name);
    json jm = {{"name", m.name},
               {"vertex", m.vertex},
               {"step", m.step},
               {"position", point(mesh, m.vertex)},
               {"confidence", nullptr},
               {"trusted", nullptr},
               {"prior_position", nullptr},
               {"fitted", nullptr},
               {"error_mm", nullptr},
               {"truth_position", nullptr}};
    if (m.confidence >= 0.0) {
      jm["confidence"] = m.confidence;
      jm["trusted"] = m.confidence >= kTrustedConfidence;
    }
    if (m.prior_vertex >= 0) {
      check(m.prior_vertex, m.name);
      jm["prior_position"] = point(mesh, m.prior_vertex);
    }
    if (m.fitted.allFinite()) jm["fitted"] = point(m.fitted);
    if (m.truth_vertex >= 0) {
      check(m.truth_vertex, m.name);
      jm["truth_position"] = point(mesh, m.truth_vertex);
      jm["error_mm"] = 1000.0 * (mesh.V.row(m.vertex) - mesh.V.row(m.truth_vertex)).norm();
    }
    markers.push_back(std::move(jm));
  }
  // Each frame's placements by marker name (the slider moves the spheres there).
  json frames = json::array();
  for (const ReportFrame& f : report.frames) {
    json placed = json::object();
    for (const ReportMarker& m : f.markers) {
      check(m.vertex, m.name);
      placed[m.name] = {{"vertex", m.vertex},
                        {"position", point(mesh, m.vertex)},
                        {"confidence", m.confidence >= 0.0 ? json(m.confidence) : json(nullptr)},
                        {"fitted", m.fitted.allFinite() ? point(m.fitted) : json(nullptr)}};
    }
    frames.push_back({{"label", f.label}, {"markers", placed}});
  }
  const json data = {{"title", report.title},
                     {"method", report.method},
                     {"mesh", {{"positions", positions}, {"faces", faces}}},
                     {"markers", markers},
                     {"missing", report.missing},
                     {"frames", frames},
                     {"trusted_confidence", kTrustedConfidence}};
  // Inside <script>, "</" could end the element; "<\/" is the same JSON.
  std::string text = data.dump();
  for (std::size_t at = text.find("</"); at != std::string::npos; at = text.find("</", at + 3))
    text.replace(at, 2, "<\\/");
  constexpr std::string_view slot = "@REPORT_DATA@";
  const std::size_t at = page.find(slot);
  if (at == std::string_view::npos) throw pgm::Error("the report page has no data slot");
  pgm::write_file_atomically(path, [&](std::ostream& out) {
    out << page.substr(0, at) << text << page.substr(at + slot.size());
  });
}

}  // namespace registration
