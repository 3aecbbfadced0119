#include "registration/result_io.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pgm/error.hpp"
#include "pgm/io/atomic_file.hpp"
#include "registration/mesh.hpp"

namespace registration {

namespace {

using nlohmann::json;

json read_json(const std::filesystem::path& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw pgm::ParseError(path.string(), 0, std::string("cannot open the ") + what);
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return json::parse(text.str());
  } catch (const json::exception& e) {
    throw pgm::ParseError(path.string(), 0,
                          std::string("the ") + what + " is not valid JSON (" + e.what() + ")");
  }
}

// An object of marker name -> non-negative integer vertex.
std::map<std::string, int> vertex_map(const json& j, const std::filesystem::path& path,
                                      const std::string& what) {
  if (!j.is_object()) throw pgm::ParseError(path.string(), 0, what + " must be a JSON object");
  std::map<std::string, int> out;
  for (const auto& [name, v] : j.items()) {
    if (!v.is_number_integer() || v.get<long long>() < 0 || v.get<long long>() > INT32_MAX)
      throw pgm::ParseError(path.string(), 0,
                            what + ": the vertex of " + name +
                                " must be a non-negative integer (0-based vertex index)");
    out[name] = int(v.get<long long>());
  }
  return out;
}

}  // namespace

std::map<std::string, int> read_priors(const std::filesystem::path& path) {
  return vertex_map(read_json(path, "priors file"), path, "priors");
}

void write_priors(const std::filesystem::path& path, const std::map<std::string, int>& priors) {
  const json j(priors);
  pgm::write_file_atomically(path, [&](std::ostream& out) { out << j.dump(2) << "\n"; });
}

namespace {

json markers_json(const Registration& r, double k) {
  json markers = json::array();
  for (const PlacedMarker& m : r.markers) {
    json jm = {{"name", m.name},
               {"vertex", m.vertex},
               {"position", {m.position.x() * k, m.position.y() * k, m.position.z() * k}},
               {"step", m.step},
               {"prior_vertex", m.prior_vertex}};
    if (m.confidence >= 0.0) {
      jm["confidence"] = m.confidence;
      jm["trusted"] = m.confidence >= kTrustedConfidence;
    }
    if (m.fitted.allFinite())
      jm["fitted_position"] = {m.fitted.x() * k, m.fitted.y() * k, m.fitted.z() * k};
    if (m.spread >= 0.0) {
      jm["spread_mm"] = m.spread * 1000.0;
      jm["frames"] = m.frames;
    }
    markers.push_back(jm);
  }
  return markers;
}

// A "markers" array into `out`; positions in file units times `metres_per_unit`.
void read_markers(const json& array, const std::filesystem::path& path, double metres_per_unit,
                  const std::string& where, ResultMarkers& out) {
  if (!array.is_array())
    throw pgm::ParseError(path.string(), 0, where + "\"markers\" must be an array");
  for (const json& m : array) {
    if (!m.is_object() || !m.contains("name") || !m["name"].is_string() || !m.contains("vertex") ||
        !m["vertex"].is_number_integer() || m["vertex"].get<long long>() < 0 ||
        m["vertex"].get<long long>() > INT32_MAX)
      throw pgm::ParseError(path.string(), 0,
                            where + "every marker needs a \"name\" and a non-negative \"vertex\"");
    const std::string name = m["name"].get<std::string>();
    out.vertex[name] = int(m["vertex"].get<long long>());
    if (m.contains("confidence") && m["confidence"].is_number())
      out.confidence[name] = m["confidence"].get<double>();
    if (m.contains("step") && m["step"].is_number_integer())
      out.step[name] = int(m["step"].get<long long>());
    if (m.contains("prior_vertex") && m["prior_vertex"].is_number_integer())
      out.prior_vertex[name] = int(m["prior_vertex"].get<long long>());
    if (const auto f = m.find("fitted_position"); f != m.end()) {
      if (!f->is_array() || f->size() != 3 || !(*f)[0].is_number() || !(*f)[1].is_number() ||
          !(*f)[2].is_number())
        throw pgm::ParseError(path.string(), 0,
                              where + name + ": \"fitted_position\" must be [x, y, z]");
      const Eigen::Vector3d p((*f)[0].get<double>(), (*f)[1].get<double>(), (*f)[2].get<double>());
      if (!p.allFinite())
        throw pgm::ParseError(path.string(), 0,
                              where + name + ": \"fitted_position\" is not finite");
      out.fitted[name] = p * metres_per_unit;
    }
  }
}

}  // namespace

void write_result(const std::filesystem::path& path, const Registration& r, const RunInfo& info,
                  const std::vector<Registration>& frames) {
  const double k = 1.0 / info.metres_per_unit;
  const json markers = markers_json(r, k);
  json steps = json::array();
  double total_steps = 0.0;
  for (const StepReport& s : r.steps) {
    steps.push_back({{"markers", s.markers},
                     {"edges", s.edges},
                     {"states_kept", s.states_kept},
                     {"states_total", s.states_total},
                     {"seconds", s.seconds},
                     {"kernels", s.kernels}});
    total_steps += s.seconds;
  }
  json j = {
      {"markers", markers},
      {"missing", r.missing},
      {"ignored", r.ignored},
      {"parameters",
       {{"method", to_string(r.method)},
        {"fit_iterations", r.fit_iterations},
        {"sigma", r.sigma * k},
        {"delta", r.delta * k},
        {"scale", r.scale},
        {"mesh_height", r.height * k},
        {"units", info.units}}},
      {"steps", steps},
      {"timing_s", {{"registration", r.seconds}, {"inference_steps", total_steps}}},
      {"inputs",
       {{"mesh", info.mesh},
        {"mesh_groups", info.mesh_groups},
        {"markers", info.markers},
        {"frame", info.frame},
        {"frames", info.frames},
        {"frame_choice", info.frame_choice},
        {"priors", info.priors},
        {"marker_set", info.marker_set},
        {"skeleton", info.skeleton},
        {"motion", info.motion}}},
  };
  if (frames.size() > 1) {
    json per_frame = json::array();
    for (std::size_t f = 0; f < frames.size(); ++f)
      per_frame.push_back({{"frame", f < info.frames.size() ? info.frames[f] : f},
                           {"markers", markers_json(frames[f], k)}});
    j["per_frame"] = per_frame;
  }
  pgm::write_file_atomically(path, [&](std::ostream& out) { out << j.dump(2) << "\n"; });
}

ResultFile read_result(const std::filesystem::path& path) {
  const json j = read_json(path, "result file");
  if (!j.is_object() || !j.contains("markers") || !j["markers"].is_array())
    throw pgm::ParseError(path.string(), 0, "a result file needs a \"markers\" array");
  ResultFile out;
  // Positions are in the mesh file's units, which "parameters" names (metres when it does not).
  double metres_per_unit = 1.0;
  if (const auto p = j.find("parameters"); p != j.end() && p->is_object()) {
    if (const auto u = p->find("units"); u != p->end() && u->is_string()) try {
        metres_per_unit = registration::metres_per_unit(length_unit_from_string(*u));
      } catch (const pgm::Error& e) {
        throw pgm::ParseError(path.string(), 0, std::string("parameters.units: ") + e.what());
      }
    if (const auto m = p->find("method"); m != p->end() && m->is_string()) out.method = *m;
  }
  read_markers(j["markers"], path, metres_per_unit, "", out);
  if (const auto pf = j.find("per_frame"); pf != j.end()) {
    if (!pf->is_array()) throw pgm::ParseError(path.string(), 0, "\"per_frame\" must be an array");
    for (const json& f : *pf) {
      if (!f.is_object() || !f.contains("frame") || !f["frame"].is_number_integer() ||
          f["frame"].get<long long>() < 0 || !f.contains("markers"))
        throw pgm::ParseError(path.string(), 0,
                              "each \"per_frame\" entry needs a non-negative \"frame\" and "
                              "\"markers\"");
      ResultFrame frame;
      frame.frame = f["frame"].get<long long>();
      read_markers(f["markers"], path, metres_per_unit,
                   "per_frame, frame " + std::to_string(frame.frame) + ": ", frame.markers);
      out.frames.push_back(std::move(frame));
    }
  }
  if (const auto in = j.find("inputs"); in != j.end() && in->is_object())
    if (const auto g = in->find("mesh_groups"); g != in->end() && g->is_array())
      for (const json& name : *g)
        if (name.is_string()) out.mesh_groups.push_back(name.get<std::string>());
  if (j.contains("missing") && j["missing"].is_array())
    for (const json& m : j["missing"])
      if (m.is_string()) out.missing.push_back(m.get<std::string>());
  return out;
}

TruthFile read_truth(const std::filesystem::path& path) {
  const json j = read_json(path, "truth file");
  if (!j.is_object() || !j.contains("markers"))
    throw pgm::ParseError(path.string(), 0, "a truth file needs a \"markers\" object");
  TruthFile t;
  t.markers = vertex_map(j["markers"], path, "truth markers");
  if (j.contains("height_m") && j["height_m"].is_number()) t.height_m = j["height_m"].get<double>();
  try {
    if (j.contains("parts")) t.parts = j["parts"].get<std::vector<std::string>>();
  } catch (const json::exception&) {
    throw pgm::ParseError(path.string(), 0, "\"parts\" must be strings");
  }
  if (j.contains("vertex_part")) {
    // Each checked as an integer first: converting a float such as 1e300 to int is undefined.
    if (!j["vertex_part"].is_array())
      throw pgm::ParseError(path.string(), 0, "\"vertex_part\" must be an array of integers");
    for (const json& v : j["vertex_part"]) {
      if (!v.is_number_integer() || v.get<long long>() < 0 ||
          v.get<long long>() >= (long long)t.parts.size())
        throw pgm::ParseError(
            path.string(), 0,
            "\"vertex_part\" holds a value that is not the index of a listed part");
      t.vertex_part.push_back(int(v.get<long long>()));
    }
  }
  return t;
}

}  // namespace registration
