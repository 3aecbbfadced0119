// write_ply and write_obj: ASCII, written atomically; write_glb through assimp's glTF exporter.
// Numbers go through std::to_chars, which is independent of the locale and gives the shortest text
// that reads back to the same double.

#include <assimp/material.h>
#include <assimp/scene.h>

#include <assimp/Exporter.hpp>
#include <charconv>
#include <cmath>
#include <memory>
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

// A unit sphere: an octahedron subdivided twice and pushed out (128 triangles).
struct SphereMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<unsigned, 3>> faces;
};
SphereMesh unit_sphere() {
  SphereMesh s;
  s.vertices = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  s.faces = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
             {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (int level = 0; level < 2; ++level) {
    std::vector<std::array<unsigned, 3>> finer;
    for (const auto& f : s.faces) {
      unsigned mid[3];
      for (int e = 0; e < 3; ++e) {  // shared edges get duplicate midpoints: harmless here
        s.vertices.push_back((s.vertices[f[e]] + s.vertices[f[(e + 1) % 3]]).normalized());
        mid[e] = unsigned(s.vertices.size() - 1);
      }
      finer.push_back({f[0], mid[0], mid[2]});
      finer.push_back({mid[0], f[1], mid[1]});
      finer.push_back({mid[2], mid[1], f[2]});
      finer.push_back({mid[0], mid[1], mid[2]});
    }
    s.faces = std::move(finer);
  }
  return s;
}

aiMaterial* coloured_material(const std::string& name, const std::array<unsigned char, 3>& rgb) {
  auto* m = new aiMaterial();
  const aiString n(name);
  m->AddProperty(&n, AI_MATKEY_NAME);
  const aiColor4D c(rgb[0] / 255.0f, rgb[1] / 255.0f, rgb[2] / 255.0f, 1.0f);
  m->AddProperty(&c, 1, AI_MATKEY_COLOR_DIFFUSE);
  m->AddProperty(&c, 1, AI_MATKEY_BASE_COLOR);
  return m;
}

aiMesh* triangle_mesh(const std::string& name, const std::vector<Eigen::Vector3d>& vertices,
                      const std::vector<std::array<unsigned, 3>>& faces, unsigned material) {
  auto* m = new aiMesh();
  m->mName = aiString(name);
  m->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  m->mMaterialIndex = material;
  m->mNumVertices = unsigned(vertices.size());
  m->mVertices = new aiVector3D[vertices.size()];
  for (std::size_t v = 0; v < vertices.size(); ++v)
    m->mVertices[v] =
        aiVector3D(ai_real(vertices[v].x()), ai_real(vertices[v].y()), ai_real(vertices[v].z()));
  m->mNumFaces = unsigned(faces.size());
  m->mFaces = new aiFace[faces.size()];
  for (std::size_t f = 0; f < faces.size(); ++f) {
    m->mFaces[f].mNumIndices = 3;
    m->mFaces[f].mIndices = new unsigned[3]{faces[f][0], faces[f][1], faces[f][2]};
  }
  return m;
}

aiNode* node_with_mesh(const std::string& name, unsigned mesh, aiNode* parent) {
  auto* n = new aiNode(name);
  n->mParent = parent;
  n->mNumMeshes = 1;
  n->mMeshes = new unsigned[1]{mesh};
  return n;
}

}  // namespace

void write_glb(const std::filesystem::path& path, const TriMesh& mesh,
               const std::vector<LabelledPoint>& points, double radius) {
  std::vector<ColouredPoint> coloured;
  for (const LabelledPoint& p : points) coloured.push_back({p.position, p.rgb});
  check_writable(path, mesh, coloured);
  if (!(radius > 0.0 && std::isfinite(radius)))
    throw pgm::Error(path.string() + ": cannot write: the sphere radius must be positive");

  // The scene owns what it points to: aiScene's destructor frees meshes, materials and nodes.
  auto scene = std::make_unique<aiScene>();
  const std::size_t n = points.size() + 1;
  scene->mNumMeshes = scene->mNumMaterials = unsigned(n);
  scene->mMeshes = new aiMesh*[n]();
  scene->mMaterials = new aiMaterial*[n]();
  scene->mRootNode = new aiNode("scene");
  scene->mRootNode->mNumChildren = unsigned(n);
  scene->mRootNode->mChildren = new aiNode*[n]();

  std::vector<Eigen::Vector3d> vertices(std::size_t(mesh.num_vertices()));
  for (std::size_t v = 0; v < vertices.size(); ++v) vertices[v] = mesh.V.row(Eigen::Index(v));
  std::vector<std::array<unsigned, 3>> faces(std::size_t(mesh.num_faces()));
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) faces[f][std::size_t(k)] = unsigned(mesh.F(Eigen::Index(f), k));
  scene->mMaterials[0] = coloured_material("mesh", {200, 200, 200});
  scene->mMeshes[0] = triangle_mesh("mesh", vertices, faces, 0);
  scene->mRootNode->mChildren[0] = node_with_mesh("mesh", 0, scene->mRootNode);

  const SphereMesh sphere = unit_sphere();
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::vector<Eigen::Vector3d> moved;
    for (const Eigen::Vector3d& v : sphere.vertices)
      moved.push_back(points[i].position + radius * v);
    const unsigned k = unsigned(i + 1);
    scene->mMaterials[k] = coloured_material(points[i].label, points[i].rgb);
    scene->mMeshes[k] = triangle_mesh(points[i].label, moved, sphere.faces, k);
    scene->mRootNode->mChildren[k] = node_with_mesh(points[i].label, k, scene->mRootNode);
  }

  Assimp::Exporter exporter;
  const aiExportDataBlob* blob = exporter.ExportToBlob(scene.get(), "glb2");
  if (!blob || blob->next)  // glb is one self-contained file
    throw pgm::Error(path.string() + ": glTF export failed: " + exporter.GetErrorString());
  pgm::write_file_atomically(
      path,
      [&](std::ostream& out) {
        out.write(static_cast<const char*>(blob->data), std::streamsize(blob->size));
      },
      true);
}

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
