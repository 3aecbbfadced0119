#pragma once
// Triangle meshes as plain Eigen matrices, with the file's own vertex numbering.
//
// Users' priors and results name vertices by their index in the mesh file, so a mesh is never
// reordered, welded or split: vertex k here is vertex k of the file (0-based).

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace registration {

enum class LengthUnit { Auto, Metre, Decimetre, Centimetre, Millimetre };
LengthUnit length_unit_from_string(const std::string& name);  // "auto", "m", "dm", "cm", "mm"
double metres_per_unit(LengthUnit unit);                      // Auto is not a unit: throws
const char* to_string(LengthUnit unit);                       // "auto", "m", "dm", "cm", "mm"

struct TriMesh {
  Eigen::MatrixX3d V;  // vertex positions, metres, one row per vertex in file order
  Eigen::MatrixX3i F;  // triangles (quads and polygons are fanned), 0-based vertex indices
  // Named face groups (OBJ `g`/`o`, assimp meshes): group_of_face[f] indexes group_names. Both are
  // empty when the file has no groups (PLY, an OBJ without `g`/`o` lines, generated meshes).
  std::vector<std::string> group_names;
  std::vector<int> group_of_face;
  // The unit the file's lengths were in (what Auto chose); V is in metres all the same.
  LengthUnit file_unit = LengthUnit::Metre;

  Eigen::Index num_vertices() const { return V.rows(); }
  Eigen::Index num_faces() const { return F.rows(); }
};

struct MeshReadOptions {
  LengthUnit units = LengthUnit::Auto;  // Auto: chosen so the body is 1.0-2.5 m tall
};

// Reads OBJ (tinyobjloader), PLY (the project's own reader) or anything else assimp reads (glTF,
// FBX, STL, ...), converting lengths to metres. Throws pgm::ParseError naming the file on a
// missing, truncated or corrupt file, NaN or infinite coordinates, face indices out of range, or
// a mesh without vertices or faces.
//
// Vertex numbering:
//  - OBJ and PLY: vertex k is the file's k-th vertex (`v` line or vertex element), unused ones
//    included. OBJ relative (negative) indices are resolved; groups sharing a name are merged;
//    in a file with groups, faces before the first `g` are group "default". A polygon (v0 v1 ...
//    vn) becomes the fan (v0 v1 v2), (v0 v2 v3), ... in file order, so triangle order follows face
//    order.
//  - assimp formats: the vertices of assimp's meshes, in order, each placed by the first node that
//    shows it; groups are assimp's mesh names. No step that joins or reorders vertices runs, but
//    the numbering is the file's only where assimp keeps it: formats that store attributes per
//    face corner (STL, FBX, Collada, ...) come back with one vertex per corner, and a glTF
//    primitive's accessor order is kept. Points and lines are left out.
TriMesh read_mesh(const std::filesystem::path& path, const MeshReadOptions& options = {});

// The unit Auto chooses for a raw height (mesh_height in file units): the one that makes it
// 1.0-2.5 m. Throws pgm::Error when none does.
LengthUnit guess_length_unit(double raw_height);

// Per-vertex unit normals, area-weighted over incident faces (zero for unused vertices and where
// the incident faces cancel or have no area), on the side from which faces wind counter-clockwise
// (outward for an outward-oriented mesh). Throws pgm::Error for a face index out of range.
Eigen::MatrixX3d vertex_normals(const TriMesh& mesh);

// Extent along the up axis, taken as the longest side of the bounding box of all vertices, in
// the mesh's unit (metres for a mesh from read_mesh); 0 for an empty mesh.
double mesh_height(const TriMesh& mesh);

// Vertices used by faces of the named groups, ascending and unique; throws pgm::Error naming an
// unknown group (and some that exist). With no names: every vertex used by some face.
std::vector<int> vertices_of_groups(const TriMesh& mesh, const std::vector<std::string>& groups);

// Nearest-vertex queries over a subset of a mesh's vertices (nanoflann k-d tree inside). Exact:
// the answers are those of a brute-force search (ties in distance broken arbitrarily). Keeps its
// own copy of the candidates' positions, so the mesh may go away. Queries are const and may run
// on several threads at once.
class VertexIndex {
 public:
  // Candidates: distinct mesh vertex indices, in any order. Throws pgm::Error for an index out of
  // range, a repeated one, or a candidate with a non-finite position.
  VertexIndex(const TriMesh& mesh, std::vector<int> candidates);
  ~VertexIndex();
  VertexIndex(VertexIndex&&) noexcept;
  VertexIndex& operator=(VertexIndex&&) noexcept;

  // Index (in the mesh's numbering) of the candidate vertex nearest to p. Throws pgm::Error when
  // there are no candidates or p is not finite.
  int nearest(const Eigen::Vector3d& p) const;
  // Candidates closer than `radius` to p (strictly), nearest first (equal distances by index).
  std::vector<int> within(const Eigen::Vector3d& p, double radius) const;
  const std::vector<int>& candidates() const;  // as given to the constructor

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A PLY file (ASCII) of the mesh plus coloured points, to look at in MeshLab or Blender: the mesh
// vertices (grey) come first, in order, then the points, all as coloured vertices; faces are the
// mesh's. Written to a temporary file and renamed. Points are in metres and written in `unit`.
// Throws pgm::Error for non-finite coordinates, face indices out of range or a failed write.
struct ColouredPoint {
  Eigen::Vector3d position;
  std::array<unsigned char, 3> rgb;
};
void write_ply(const std::filesystem::path& path, const TriMesh& mesh,
               const std::vector<ColouredPoint>& points, LengthUnit unit = LengthUnit::Metre);

// A glTF binary scene (.glb), which Blender and every glTF viewer open: the mesh (grey) and each
// labelled point as a sphere of `radius` metres in its colour, in a node named by its label.
// Lengths in metres (glTF's unit). Written to a temporary file and renamed; throws as write_ply
// does, and for a radius that is not positive.
struct LabelledPoint {
  std::string label;
  Eigen::Vector3d position;
  std::array<unsigned char, 3> rgb;
};
void write_glb(const std::filesystem::path& path, const TriMesh& mesh,
               const std::vector<LabelledPoint>& points, double radius);

// A Wavefront OBJ of the mesh (for generated meshes), in `unit`, written atomically: `v` lines in
// vertex order, `f` lines (1-based) in face order, with a `g` line wherever the group changes.
// read_mesh gives the same vertices, faces and groups back (group names in order of first use).
// Throws as write_ply does, and for a group name OBJ cannot hold (empty, or with tabs, line ends
// or runs of spaces).
void write_obj(const std::filesystem::path& path, const TriMesh& mesh,
               LengthUnit unit = LengthUnit::Metre);

}  // namespace registration
