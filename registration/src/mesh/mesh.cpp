// read_mesh (format dispatch, checks, units) and the small mesh queries.

#include "registration/mesh.hpp"
#include "io/path_util.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <system_error>
#include <unordered_map>
#include <vector>

#include "io/mesh_readers.hpp"
#include "pgm/error.hpp"

namespace registration {
namespace detail {

void check_readable(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status))
    throw pgm::ParseError(file, 0, "cannot open: " + (ec ? ec.message() : "no such file"));
  if (std::filesystem::is_directory(status)) throw pgm::ParseError(file, 0, "is a directory");
  if (!std::ifstream(path, std::ios::binary))
    throw pgm::ParseError(file, 0, "cannot open for reading");
}

std::string read_file_bytes(const std::filesystem::path& path) {
  check_readable(path);
  const std::string file = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw pgm::ParseError(file, 0, "cannot open for reading");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw pgm::ParseError(file, 0, "read failed");
  return bytes;
}

}  // namespace detail

namespace {

// A PLY starts with "ply" and a line end, whatever the file is called.
bool starts_like_ply(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  char head[4] = {};
  in.read(head, 4);
  return in.gcount() == 4 && head[0] == 'p' && head[1] == 'l' && head[2] == 'y' &&
         (head[3] == '\n' || head[3] == '\r');
}

TriMesh read_raw(const std::filesystem::path& path) {
  const std::string ext = detail::lower_extension(path);
  if (ext == ".obj") return detail::read_obj_file(path);
  if (ext == ".ply" || starts_like_ply(path)) return detail::read_ply_file(path);
  detail::check_readable(path);  // the same "cannot open" errors as the other formats
  return detail::read_assimp_file(path);
}

// What every reader must deliver; a reader that reports a line does so first.
void check_mesh(const TriMesh& mesh, const std::string& file) {
  if (mesh.V.rows() == 0) throw pgm::ParseError(file, 0, "the mesh has no vertices");
  if (mesh.F.rows() == 0) throw pgm::ParseError(file, 0, "the mesh has no faces");
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
    if (!mesh.V.row(v).allFinite())
      throw pgm::ParseError(file, 0,
                            "vertex " + std::to_string(v) + " has a non-finite coordinate");
  if (mesh.F.minCoeff() < 0 || mesh.F.maxCoeff() >= mesh.V.rows())
    throw pgm::ParseError(file, 0, "a face refers to a vertex out of range");
  const bool groups_ok =
      mesh.group_of_face.empty()
          ? mesh.group_names.empty()
          : mesh.group_of_face.size() == static_cast<std::size_t>(mesh.F.rows()) &&
                std::all_of(mesh.group_of_face.begin(), mesh.group_of_face.end(), [&](int g) {
                  return g >= 0 && static_cast<std::size_t>(g) < mesh.group_names.size();
                });
  if (!groups_ok) throw pgm::ParseError(file, 0, "inconsistent face groups");
}

void check_faces_in_range(const TriMesh& mesh, const char* what) {
  if (mesh.F.rows() > 0 && (mesh.F.minCoeff() < 0 || mesh.F.maxCoeff() >= mesh.V.rows()))
    throw pgm::Error(std::string(what) + ": a face refers to a vertex out of range");
}

}  // namespace

TriMesh read_mesh(const std::filesystem::path& path, const MeshReadOptions& options) {
  const std::string file = path.string();
  TriMesh mesh = read_raw(path);
  check_mesh(mesh, file);
  LengthUnit unit = options.units;
  if (unit == LengthUnit::Auto) {
    try {
      unit = guess_length_unit(mesh_height(mesh));
    } catch (const pgm::Error& e) {
      throw pgm::Error(file + ": " + e.what());
    }
  }
  mesh.V *= metres_per_unit(unit);
  mesh.file_unit = unit;
  return mesh;
}

Eigen::MatrixX3d vertex_normals(const TriMesh& mesh) {
  check_faces_in_range(mesh, "vertex_normals");
  Eigen::MatrixX3d normals = Eigen::MatrixX3d::Zero(mesh.V.rows(), 3);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const int a = mesh.F(f, 0), b = mesh.F(f, 1), c = mesh.F(f, 2);
    // The cross product's length is twice the triangle's area: area weighting for free.
    const Eigen::RowVector3d n =
        (mesh.V.row(b) - mesh.V.row(a)).cross(mesh.V.row(c) - mesh.V.row(a));
    normals.row(a) += n;
    normals.row(b) += n;
    normals.row(c) += n;
  }
  for (Eigen::Index v = 0; v < normals.rows(); ++v) {
    const double length = normals.row(v).norm();
    if (length > 0.0 && std::isfinite(length)) {
      normals.row(v) /= length;
    } else {
      normals.row(v).setZero();
    }
  }
  return normals;
}

double mesh_height(const TriMesh& mesh) {
  if (mesh.V.rows() == 0) return 0.0;
  return (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).maxCoeff();
}

std::vector<int> vertices_of_groups(const TriMesh& mesh, const std::vector<std::string>& groups) {
  check_faces_in_range(mesh, "vertices_of_groups");
  std::vector<char> wanted_group;
  if (!groups.empty()) {
    if (mesh.group_of_face.size() != static_cast<std::size_t>(mesh.F.rows()))
      throw pgm::Error("the mesh has no face groups, so it has no group '" + groups.front() + "'");
    std::unordered_map<std::string, int> id;
    for (std::size_t g = 0; g < mesh.group_names.size(); ++g)
      id.emplace(mesh.group_names[g], static_cast<int>(g));
    wanted_group.assign(mesh.group_names.size(), 0);
    for (const std::string& name : groups) {
      const auto it = id.find(name);
      if (it == id.end()) {
        constexpr std::size_t kShown = 8;
        std::string known;
        for (std::size_t g = 0; g < std::min(kShown, mesh.group_names.size()); ++g)
          known += (g ? ", " : "") + mesh.group_names[g];
        if (mesh.group_names.size() > kShown) known += ", ...";
        throw pgm::Error("the mesh has no group '" + name + "' (it has " +
                         std::to_string(mesh.group_names.size()) + " groups: " + known + ")");
      }
      wanted_group[static_cast<std::size_t>(it->second)] = 1;
    }
  }
  std::vector<char> used(static_cast<std::size_t>(mesh.V.rows()), 0);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    if (!groups.empty()) {
      const int g = mesh.group_of_face[static_cast<std::size_t>(f)];
      if (g < 0 || static_cast<std::size_t>(g) >= wanted_group.size())
        throw pgm::Error("face " + std::to_string(f) + " has group " + std::to_string(g) +
                         ", which is out of range");
      if (!wanted_group[static_cast<std::size_t>(g)]) continue;
    }
    for (int k = 0; k < 3; ++k) used[static_cast<std::size_t>(mesh.F(f, k))] = 1;
  }
  std::vector<int> vertices;
  for (std::size_t v = 0; v < used.size(); ++v)
    if (used[v]) vertices.push_back(static_cast<int>(v));
  return vertices;
}

}  // namespace registration
