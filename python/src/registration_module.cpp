// pgmreg.registration: meshes, marker trials and the registration for Python. A result comes
// back as a dict (the fields of RESULT.json's markers); arrays are NumPy arrays in metres.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "pgm/error.hpp"
#include "registration/job.hpp"
#include "registration/markers.hpp"
#include "registration/mesh.hpp"
#include "registration/mesh_priors.hpp"
#include "registration/registrar.hpp"
#include "registration/report.hpp"
#include "registration/result_io.hpp"
#include "registration/synth.hpp"

namespace py = pybind11;
namespace reg = registration;

namespace pgmreg_python {
namespace {

py::dict to_dict(const reg::Registration& r) {
  py::list markers;
  for (const reg::PlacedMarker& m : r.markers) {
    py::dict d;
    d["name"] = m.name;
    d["vertex"] = m.vertex;
    d["prior_vertex"] = m.prior_vertex;
    d["step"] = m.step;
    d["position"] = m.position;
    d["confidence"] = m.confidence >= 0.0 ? py::object(py::float_(m.confidence)) : py::none();
    d["fit_residual"] = m.fit_residual >= 0.0 ? py::object(py::float_(m.fit_residual)) : py::none();
    d["spread"] = m.spread >= 0.0 ? py::object(py::float_(m.spread)) : py::none();
    d["fitted"] = m.fitted.allFinite() ? py::object(py::cast(m.fitted)) : py::none();
    d["frames"] = m.frames;
    markers.append(d);
  }
  py::dict out;
  out["method"] = reg::to_string(r.method);
  out["markers"] = markers;
  out["missing"] = r.missing;
  out["ignored"] = r.ignored;
  out["height"] = r.height;
  out["scale"] = r.scale;
  out["sigma"] = r.sigma;
  out["delta"] = r.delta;
  out["seconds"] = r.seconds;
  return out;
}

reg::RegistrationOptions options_of(const std::string& method, double delta_frac, double sigma_frac,
                                    const std::string& kernel) {
  reg::RegistrationOptions o;
  o.method = reg::method_from_string(method);
  o.paper.delta_frac = delta_frac;
  o.paper.sigma_frac = sigma_frac;
  o.paper.kernel = pgm::message_kernel_from_string(kernel);
  reg::validate(o);
  return o;
}

reg::synth::Case demo(int target_vertices, int frames, unsigned seed) {
  if (target_vertices < 500 || frames < 1)
    throw pgm::Error("demo case: needs at least 500 vertices and one frame");
  reg::synth::CaseOptions o;
  o.body.target_vertices = target_vertices;
  o.frames = frames;
  o.prior_seed = seed;
  o.frame.seed = seed;
  return reg::synth::make_case(o);
}

}  // namespace

void bind_registration(py::module_& m) {
  m.doc() =
      "registration: which mesh vertex each motion-capture marker sits on (errors are "
      "pgmreg.pgm.Error and its subclasses)";

  py::class_<reg::TriMesh>(m, "Mesh", "A triangle mesh in metres, in the file's vertex numbering")
      .def_readonly("V", &reg::TriMesh::V, "vertex positions, N x 3, metres")
      .def_readonly("F", &reg::TriMesh::F, "triangles, M x 3, 0-based")
      .def_readonly("group_names", &reg::TriMesh::group_names)
      .def_property_readonly(
          "file_unit", [](const reg::TriMesh& mesh) { return reg::to_string(mesh.file_unit); })
      .def_property_readonly("num_vertices", &reg::TriMesh::num_vertices)
      .def_property_readonly("num_faces", &reg::TriMesh::num_faces)
      .def_property_readonly("height", &reg::mesh_height);
  m.def(
      "read_mesh",
      [](const std::filesystem::path& path, const std::string& units) {
        reg::MeshReadOptions o;
        o.units = reg::length_unit_from_string(units);
        return reg::read_mesh(path, o);
      },
      py::arg("path"), py::arg("units") = "auto",
      "OBJ, PLY or anything assimp reads; units auto, m, dm, cm or mm");
  m.def("vertices_of_groups", &reg::vertices_of_groups, py::arg("mesh"), py::arg("groups"),
        "the vertices of the named face groups (all vertices for an empty list)");

  py::class_<reg::MarkerFrame>(m, "MarkerFrame", "One frame of labelled markers")
      .def(py::init([](std::vector<std::string> names, const Eigen::Matrix3Xd& positions) {
             if (Eigen::Index(names.size()) != positions.cols())
               throw pgm::Error("a marker frame needs one name per column of positions (3 x N)");
             reg::MarkerFrame f;
             f.names = std::move(names);
             f.positions = positions;
             for (Eigen::Index c = 0; c < positions.cols(); ++c)
               f.valid.push_back(positions.col(c).allFinite() ? 1 : 0);
             return f;
           }),
           py::arg("names"), py::arg("positions"),
           "positions: 3 x N metres; a column with NaN is a missing marker")
      .def_readonly("names", &reg::MarkerFrame::names)
      .def_readonly("positions", &reg::MarkerFrame::positions, "3 x N, metres")
      .def_property_readonly("valid", [](const reg::MarkerFrame& f) {
        return std::vector<bool>(f.valid.begin(), f.valid.end());
      });
  py::class_<reg::MarkerTrial>(m, "MarkerTrial", "Marker trajectories of a trial")
      .def_readonly("labels", &reg::MarkerTrial::labels)
      .def_readonly("names", &reg::MarkerTrial::names)
      .def_readonly("frame_rate", &reg::MarkerTrial::frame_rate)
      .def_readonly("first_frame", &reg::MarkerTrial::first_frame)
      .def_readonly("source_units", &reg::MarkerTrial::source_units)
      .def_property_readonly("num_frames", &reg::MarkerTrial::num_frames)
      .def("frame", &reg::MarkerTrial::frame, py::arg("index"));
  m.def("read_markers", &reg::read_markers, py::arg("path"), "C3D, TRC or CSV, in metres");
  m.def("read_priors", &reg::read_priors, py::arg("path"), "priors.json: {marker: vertex}");
  m.def(
      "propose_priors",
      [](const reg::TriMesh& mesh, const std::vector<int>& candidates, const std::string& up,
         const std::string& front) {
        reg::PriorProposalOptions o;
        if (up != "auto") o.up = reg::signed_axis_from_string(up);
        if (front != "auto") o.front = reg::signed_axis_from_string(front);
        const reg::PriorProposal p = reg::propose_priors(mesh, candidates, o);
        py::dict out;
        out["priors"] = p.priors;
        out["up"] = p.up.name();
        out["front"] = p.front.name();
        out["height"] = p.height;
        return out;
      },
      py::arg("mesh"), py::arg("candidates") = std::vector<int>{}, py::arg("up") = "auto",
      py::arg("front") = "auto",
      "the first step's priors proposed from a standing humanoid mesh: {priors, up, front, "
      "height}");

  py::class_<reg::Registrar>(m, "Registrar",
                             "Registers frames onto one mesh from the first step's priors")
      .def(py::init([](const reg::TriMesh& mesh, std::vector<int> candidates,
                       std::map<std::string, int> priors, const std::string& method,
                       double delta_frac, double sigma_frac, const std::string& kernel) {
             if (candidates.empty()) candidates = reg::vertices_of_groups(mesh, {});
             return reg::Registrar(mesh, std::move(candidates), reg::MarkerSet::cmu41(),
                                   std::move(priors),
                                   options_of(method, delta_frac, sigma_frac, kernel));
           }),
           py::arg("mesh"), py::arg("candidates"), py::arg("priors"), py::arg("method") = "auto",
           py::arg("delta_frac") = 0.02, py::arg("sigma_frac") = 0.02, py::arg("kernel") = "auto",
           "candidates: the vertices markers may land on (empty: all); priors: {marker: vertex}; "
           "method: auto (body fit, markers only), paper or bodyfit; the CMU 41-marker set")
      .def(
          "run",
          [](const reg::Registrar& r, const reg::MarkerFrame& frame) {
            reg::Registration out;
            {
              py::gil_scoped_release release;
              out = r.run(frame);
            }
            return to_dict(out);
          },
          py::arg("frame"), "one frame's registration as a dict")
      .def_property_readonly("height", &reg::Registrar::height);

  m.def(
      "register_trial",
      [](const std::string& mesh, const std::string& markers, const std::string& priors,
         const std::vector<std::string>& mesh_groups, const std::string& mesh_units,
         const std::string& frame, const std::string& frames, const std::string& method,
         const std::string& marker_set, const std::string& skeleton, const std::string& motion) {
        reg::RegistrationRequest q;
        q.mesh = mesh;
        q.markers = markers;
        q.priors = priors;
        q.mesh_groups = mesh_groups;
        q.mesh_units = reg::length_unit_from_string(mesh_units);
        q.frame = frame;
        q.frames = frames;
        q.marker_set = marker_set;
        q.skeleton = skeleton;
        q.motion = motion;
        q.options.method = reg::method_from_string(method);
        reg::TrialRegistration t;
        {
          py::gil_scoped_release release;
          t = reg::register_trial(q);
        }
        return to_dict(t.result);
      },
      py::arg("mesh"), py::arg("markers"), py::arg("priors"),
      py::arg("mesh_groups") = std::vector<std::string>{}, py::arg("mesh_units") = "auto",
      py::arg("frame") = "auto", py::arg("frames") = "", py::arg("method") = "auto",
      py::arg("marker_set") = "", py::arg("skeleton") = "", py::arg("motion") = "",
      "what `mocapreg register` does, from files: frame (a number, auto) or frames (a range, "
      "fused); skeleton and motion (ASF, AMC) for the articulated method");

  m.def(
      "write_report",
      [](const std::filesystem::path& path, const reg::TriMesh& mesh, const py::dict& result,
         const std::string& title, const std::optional<std::map<std::string, int>>& truth,
         const std::vector<std::string>& mesh_groups) {
        reg::Report report;
        report.title = title;
        report.method = result.contains("method") ? result["method"].cast<std::string>() : "";
        report.mesh_groups = mesh_groups;
        if (result.contains("missing"))
          report.missing = result["missing"].cast<std::vector<std::string>>();
        for (const auto& item : result["markers"].cast<py::list>()) {
          const py::dict m = item.cast<py::dict>();
          reg::ReportMarker r;
          r.name = m["name"].cast<std::string>();
          r.vertex = m["vertex"].cast<int>();
          if (m.contains("prior_vertex")) r.prior_vertex = m["prior_vertex"].cast<int>();
          if (m.contains("step")) r.step = m["step"].cast<int>();
          if (m.contains("confidence") && !m["confidence"].is_none())
            r.confidence = m["confidence"].cast<double>();
          if (m.contains("fitted") && !m["fitted"].is_none())
            r.fitted = m["fitted"].cast<Eigen::Vector3d>();
          if (truth)
            if (const auto it = truth->find(r.name); it != truth->end())
              r.truth_vertex = it->second;
          report.markers.push_back(r);
        }
        reg::write_report(path, mesh, report);
      },
      py::arg("path"), py::arg("mesh"), py::arg("result"), py::arg("title") = "pgmreg report",
      py::arg("truth") = py::none(), py::arg("mesh_groups") = std::vector<std::string>{},
      "the HTML page of a result dict (Registrar.run, register_trial) on its mesh, as "
      "`mocapreg --report` writes it; truth: {marker: vertex} for each marker's error");
  m.def("report_available", &reg::report_available,
        "whether this build has the HTML report (it needs Node.js and web/node_modules)");
  m.def(
      "demo_case",
      [](int target_vertices, int frames, unsigned seed) {
        reg::synth::Case c = demo(target_vertices, frames, seed);
        py::dict out;
        out["mesh"] = std::move(c.body.mesh);
        out["trial"] = std::move(c.trial);
        out["priors"] = c.priors;
        out["truth"] = c.body.marker_vertex;
        return out;
      },
      py::arg("target_vertices") = 3000, py::arg("frames") = 1, py::arg("seed") = 1,
      "the generated demo body walking: {mesh, trial, priors, truth: {marker: vertex}}");
  m.def(
      "write_demo_case",
      [](const std::filesystem::path& dir, int target_vertices, int frames, unsigned seed) {
        py::gil_scoped_release release;
        reg::synth::write_case(dir, demo(target_vertices, frames, seed));
      },
      py::arg("directory"), py::arg("target_vertices") = 3000, py::arg("frames") = 1,
      py::arg("seed") = 1,
      "the same case as files, as `mocapreg demo` writes them: body.obj, trial.c3d, priors.json, "
      "truth.json, skeleton.asf, motion.amc");
}

}  // namespace pgmreg_python
