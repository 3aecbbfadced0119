// VertexIndex: a nanoflann k-d tree over copies of the candidate vertices' positions.

#include <nanoflann.hpp>

#include <algorithm>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "pgm/error.hpp"
#include "registration/mesh.hpp"

namespace registration {
namespace {

// nanoflann's view of the points: kdtree_get_point_count / kdtree_get_pt / kdtree_get_bbox.
struct PointCloud {
  std::vector<Eigen::Vector3d> points;

  std::size_t kdtree_get_point_count() const { return points.size(); }
  double kdtree_get_pt(std::uint32_t i, std::size_t axis) const {
    return points[i][static_cast<Eigen::Index>(axis)];
  }
  template <class BoundingBox>
  bool kdtree_get_bbox(BoundingBox&) const {
    return false;  // let nanoflann compute it
  }
};

using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointCloud>,
                                                   PointCloud, 3, std::uint32_t>;

}  // namespace

struct VertexIndex::Impl {
  std::vector<int> candidates;
  PointCloud cloud;
  // Refers to `cloud`, so an Impl never moves (VertexIndex moves its pointer).
  KdTree tree{3, cloud,
              nanoflann::KDTreeSingleIndexAdaptorParams(
                  10, nanoflann::KDTreeSingleIndexAdaptorFlags::SkipInitialBuildIndex)};
};

VertexIndex::VertexIndex(const TriMesh& mesh, std::vector<int> candidates)
    : impl_(std::make_unique<Impl>()) {
  std::vector<char> seen(static_cast<std::size_t>(mesh.V.rows()), 0);
  impl_->cloud.points.reserve(candidates.size());
  for (const int v : candidates) {
    if (v < 0 || v >= mesh.V.rows())
      throw pgm::Error("VertexIndex: candidate vertex " + std::to_string(v) +
                       " is out of range (the mesh has " + std::to_string(mesh.V.rows()) +
                       " vertices)");
    if (seen[static_cast<std::size_t>(v)]++)
      throw pgm::Error("VertexIndex: candidate vertex " + std::to_string(v) + " is repeated");
    const Eigen::Vector3d p = mesh.V.row(v).transpose();
    if (!p.allFinite())
      throw pgm::Error("VertexIndex: candidate vertex " + std::to_string(v) +
                       " has a non-finite position");
    impl_->cloud.points.push_back(p);
  }
  impl_->candidates = std::move(candidates);
  impl_->tree.buildIndex();
}

VertexIndex::~VertexIndex() = default;
VertexIndex::VertexIndex(VertexIndex&&) noexcept = default;
VertexIndex& VertexIndex::operator=(VertexIndex&&) noexcept = default;

int VertexIndex::nearest(const Eigen::Vector3d& p) const {
  if (impl_->candidates.empty()) throw pgm::Error("VertexIndex: no candidate vertices");
  if (!p.allFinite()) throw pgm::Error("VertexIndex: query point is not finite");
  std::uint32_t index = 0;
  double squared_distance = 0.0;
  impl_->tree.knnSearch(p.data(), 1, &index, &squared_distance);
  return impl_->candidates[index];
}

std::vector<int> VertexIndex::within(const Eigen::Vector3d& p, double radius) const {
  if (!p.allFinite()) throw pgm::Error("VertexIndex: query point is not finite");
  if (!(radius >= 0.0)) throw pgm::Error("VertexIndex: search radius must be 0 or more");
  std::vector<int> found;
  if (impl_->candidates.empty()) return found;
  // nanoflann's L2 metrics work in squared distances.
  std::vector<std::pair<std::uint32_t, double>> matches;
  impl_->tree.radiusSearch(p.data(), radius * radius, matches,
                           nanoflann::SearchParams(32, 0.0f, false));
  std::sort(matches.begin(), matches.end(), [&](const auto& a, const auto& b) {
    if (a.second != b.second) return a.second < b.second;
    return impl_->candidates[a.first] < impl_->candidates[b.first];
  });
  found.reserve(matches.size());
  for (const auto& m : matches) found.push_back(impl_->candidates[m.first]);
  return found;
}

const std::vector<int>& VertexIndex::candidates() const {
  return impl_->candidates;
}

}  // namespace registration
