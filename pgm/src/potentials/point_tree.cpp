#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/Eigenvalues>

#include "kd_boxes.hpp"

namespace pgm::detail {

namespace {

// Splits slots [begin, end) at the median of their widest axis (ties broken by state index, so
// the order does not depend on the library's nth_element); returns the split.
int split_at_median(PointTree& t, int begin, int end) {
  const std::array<const std::vector<double>*, 3> axes{&t.x, &t.y, &t.z};
  std::array<double, 3> lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (int k = begin; k < end; ++k)
    for (std::size_t a = 0; a < 3; ++a) {
      const double v = (*axes[a])[std::size_t(t.order[std::size_t(k)])];
      lo[a] = std::min(lo[a], v);
      hi[a] = std::max(hi[a], v);
    }
  std::size_t axis = 0;
  for (std::size_t a = 1; a < 3; ++a)
    if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
  const std::vector<double>& c = *axes[axis];
  const int mid = begin + (end - begin) / 2;
  std::nth_element(t.order.begin() + begin, t.order.begin() + mid, t.order.begin() + end,
                   [&](int p, int q) {
                     const double cp = c[std::size_t(p)], cq = c[std::size_t(q)];
                     return cp < cq || (cp == cq && p < q);
                   });
  return mid;
}

// Splits slots [begin, end) at the median of their widest axis until leaves are small.
void build_boxes(PointTree& t, int begin, int end) {
  const int index = static_cast<int>(t.boxes.size());
  t.boxes.push_back({});
  PointTree::Box box;
  box.begin = begin;
  box.end = end;
  box.lo = {INFINITY, INFINITY, INFINITY};
  box.hi = {-INFINITY, -INFINITY, -INFINITY};
  const std::array<const std::vector<double>*, 3> axes{&t.x, &t.y, &t.z};
  for (int k = begin; k < end; ++k)
    for (std::size_t a = 0; a < 3; ++a) {
      const double v = (*axes[a])[std::size_t(t.order[std::size_t(k)])];
      box.lo[a] = std::min(box.lo[a], v);
      box.hi[a] = std::max(box.hi[a], v);
    }
  if (end - begin > PointTree::kLeafSize) {
    const int mid = split_at_median(t, begin, end);
    box.left = static_cast<int>(t.boxes.size());
    build_boxes(t, begin, mid);
    box.right = static_cast<int>(t.boxes.size());
    build_boxes(t, mid, end);
  }
  t.boxes[std::size_t(index)] = box;
}

// The principal frame of one leaf's points, and their coordinates in it.
void frame_leaf(PointTree& t, int leaf) {
  const PointTree::Box& box = t.boxes[std::size_t(t.leaves[std::size_t(leaf)])];
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  auto point = [&](int k) {
    const auto s = std::size_t(k);
    return Eigen::Vector3d(t.tx[s], t.ty[s], t.tz[s]);
  };
  for (int k = box.begin; k < box.end; ++k) mean += point(k);
  mean /= double(box.end - box.begin);
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (int k = box.begin; k < box.end; ++k)
    scatter += (point(k) - mean) * (point(k) - mean).transpose();
  // Any orthonormal frame gives valid bounds; the principal one gives the thinnest extents.
  const Eigen::Matrix3d axes =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvectors();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (int k = box.begin; k < box.end; ++k) {
    const Eigen::Vector3d y = axes.transpose() * (point(k) - mean);
    lo = lo.cwiseMin(y);
    hi = hi.cwiseMax(y);
  }
  const Eigen::Vector3d centre = mean + axes * (0.5 * (lo + hi));
  PointTree::LeafFrame& f = t.frames[std::size_t(leaf)];
  // Half-widths widened past the rounding of the projections (relative to the coordinates).
  const double slack = 1e-12 * (t.max_abs + 1e-300);
  for (int d = 0; d < 3; ++d) {
    f.centre[std::size_t(d)] = centre[d];
    for (int e = 0; e < 3; ++e) f.axis[std::size_t(d)][std::size_t(e)] = axes(e, d);
  }
  double r2 = 0.0;
  for (int k = box.begin; k < box.end; ++k) {
    auto& y = t.local[std::size_t(k)];
    for (std::size_t d = 0; d < 3; ++d) {
      const auto& e = f.axis[d];
      y[d] = e[0] * (t.tx[std::size_t(k)] - f.centre[0]) +
             e[1] * (t.ty[std::size_t(k)] - f.centre[1]) +
             e[2] * (t.tz[std::size_t(k)] - f.centre[2]);
    }
  }
  for (std::size_t d = 0; d < 3; ++d) {
    double h = 0.0;
    for (int k = box.begin; k < box.end; ++k) h = std::max(h, std::abs(t.local[std::size_t(k)][d]));
    f.half[d] = h * (1.0 + 1e-9) + slack;
    r2 += f.half[d] * f.half[d];
  }
  f.radius = std::sqrt(r2) * (1.0 + 1e-9);
}

}  // namespace

PointTree::PointTree(const std::vector<DistancePotential::Point>& points) {
  const std::size_t n = points.size();
  x.resize(n);
  y.resize(n);
  z.resize(n);
  fx.resize(n);
  fy.resize(n);
  fz.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = points[i][0];
    y[i] = points[i][1];
    z[i] = points[i][2];
    fx[i] = static_cast<float>(x[i]);
    fy[i] = static_cast<float>(y[i]);
    fz[i] = static_cast<float>(z[i]);
    for (double c : points[i]) max_abs = std::max(max_abs, std::abs(c));
  }
  order.resize(n);
  std::iota(order.begin(), order.end(), 0);
  boxes.reserve(4 * n / kLeafSize + 2);
  build_boxes(*this, 0, static_cast<int>(n));
  for (std::size_t b = 0; b < boxes.size(); ++b)
    if (boxes[b].left < 0) {
      boxes[b].leaf = static_cast<int>(leaves.size());
      leaves.push_back(static_cast<int>(b));
    }
  tx.resize(n);
  ty.resize(n);
  tz.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto s = std::size_t(order[k]);
    tx[k] = x[s];
    ty[k] = y[s];
    tz[k] = z[s];
  }
  frames.resize(leaves.size());
  local.resize(n);
  for (std::size_t l = 0; l < leaves.size(); ++l) frame_leaf(*this, static_cast<int>(l));
}

}  // namespace pgm::detail
