// write_ply and write_obj: ASCII, written atomically. Numbers go through std::to_chars, which is
// independent of the locale and gives the shortest text that reads back to the same double.

#include <charconv>
#include <ostream>
#include <string>
#include <vector>

#include "pgm/error.hpp"
#include "pgm/io/atomic_file.hpp"
#include "registration/mesh.hpp"

namespace registration {
namespace {

void put_number(std::ostream& out, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.write(buffer, result.ptr - buffer);
}

void put_xyz(std::ostream& out, const Eigen::Vector3d& p) {
  put_number(out, p.x());
  out << ' ';
  put_number(out, p.y());
  out << ' ';
  put_number(out, p.z());
}

// Refuses what would make a broken file: a face out of range or a non-finite coordinate.
void check_writable(const std::filesystem::path& path, const TriMesh& mesh,
                    const std::vector<ColouredPoint>& points) {
  const std::string file = path.string();
  if (mesh.F.rows() > 0 && (mesh.F.minCoeff() < 0 || mesh.F.maxCoeff() >= mesh.V.rows()))
    throw pgm::Error(file + ": cannot write: a face refers to a vertex out of range");
  if (!mesh.V.allFinite())
    throw pgm::Error(file + ": cannot write: the mesh has a non-finite coordinate");
  for (const ColouredPoint& p : points)
    if (!p.position.allFinite())
      throw pgm::Error(file + ": cannot write: a point has a non-finite coordinate");
}

// A `g` line holds words; readers join several with single spaces, so such a name reads back.
bool obj_group_name_ok(const std::string& name) {
  return !name.empty() && name.front() != ' ' && name.back() != ' ' &&
         name.find("  ") == std::string::npos && name.find_first_of("\t\r\n") == std::string::npos;
}

}  // namespace

void write_ply(const std::filesystem::path& path, const TriMesh& mesh,
               const std::vector<ColouredPoint>& points, LengthUnit unit) {
  check_writable(path, mesh, points);
  const double scale = 1.0 / metres_per_unit(unit);
  constexpr int kGrey = 190;  // the mesh, so the coloured points stand out
  pgm::write_file_atomically(path, [&](std::ostream& out) {
    out << "ply\nformat ascii 1.0\ncomment written by pgmreg; lengths in " << to_string(unit)
        << "\ncomment the first " << mesh.V.rows() << " vertices are the mesh's, the other "
        << points.size() << " are marked points\n"
        << "element vertex " << mesh.V.rows() + static_cast<Eigen::Index>(points.size()) << '\n'
        << "property double x\nproperty double y\nproperty double z\n"
        << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
        << "element face " << mesh.F.rows() << '\n'
        << "property list uchar int vertex_indices\nend_header\n";
    for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
      put_xyz(out, mesh.V.row(v).transpose() * scale);
      out << ' ' << kGrey << ' ' << kGrey << ' ' << kGrey << '\n';
    }
    for (const ColouredPoint& p : points) {
      put_xyz(out, p.position * scale);
      out << ' ' << int{p.rgb[0]} << ' ' << int{p.rgb[1]} << ' ' << int{p.rgb[2]} << '\n';
    }
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
      out << "3 " << mesh.F(f, 0) << ' ' << mesh.F(f, 1) << ' ' << mesh.F(f, 2) << '\n';
  });
}

void write_obj(const std::filesystem::path& path, const TriMesh& mesh, LengthUnit unit) {
  check_writable(path, mesh, {});
  const bool grouped = !mesh.group_of_face.empty();
  if (grouped && mesh.group_of_face.size() != static_cast<std::size_t>(mesh.F.rows()))
    throw pgm::Error(path.string() + ": cannot write: group_of_face has " +
                     std::to_string(mesh.group_of_face.size()) + " entries for " +
                     std::to_string(mesh.F.rows()) + " faces");
  for (const int g : mesh.group_of_face)
    if (g < 0 || static_cast<std::size_t>(g) >= mesh.group_names.size())
      throw pgm::Error(path.string() + ": cannot write: a face's group is out of range");
  for (const std::string& name : mesh.group_names)
    if (!obj_group_name_ok(name))
      throw pgm::Error(path.string() + ": cannot write group name '" + name +
                       "' (an OBJ group name is words separated by single spaces)");
  const double scale = 1.0 / metres_per_unit(unit);
  pgm::write_file_atomically(path, [&](std::ostream& out) {
    out << "# written by pgmreg; lengths in " << to_string(unit) << '\n';
    for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
      out << "v ";
      put_xyz(out, mesh.V.row(v).transpose() * scale);
      out << '\n';
    }
    int group = -1;
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
      if (grouped && mesh.group_of_face[static_cast<std::size_t>(f)] != group) {
        group = mesh.group_of_face[static_cast<std::size_t>(f)];
        out << "g " << mesh.group_names[static_cast<std::size_t>(group)] << '\n';
      }
      out << "f " << mesh.F(f, 0) + 1 << ' ' << mesh.F(f, 1) + 1 << ' ' << mesh.F(f, 2) + 1 << '\n';
    }
  });
}

}  // namespace registration
