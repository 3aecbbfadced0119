#include "limb_rings.hpp"

#include <cmath>
#include <functional>
#include <limits>
#include <queue>

namespace registration::detail {

using Vec = Eigen::Vector3d;

LimbRings::LimbRings(const Eigen::MatrixX3d& V, const std::vector<Eigen::Vector3i>& faces,
                     const std::vector<char>& in_limb, const std::vector<int>& sources)
    : V_(V), distance_(std::size_t(V.rows()), std::numeric_limits<double>::infinity()) {
  std::vector<std::vector<int>> next(std::size_t(V.rows()));
  for (const Eigen::Vector3i& f : faces)
    for (int e = 0; e < 3; ++e) {
      const int a = f(e), b = f((e + 1) % 3);
      if (in_limb[std::size_t(a)] && in_limb[std::size_t(b)]) {
        next[std::size_t(a)].push_back(b);
        next[std::size_t(b)].push_back(a);
      }
    }
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for (int s : sources) {
    distance_[std::size_t(s)] = 0.0;
    queue.push({0.0, s});
  }
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > distance_[std::size_t(v)]) continue;
    reached_.push_back(v);
    length_ = std::max(length_, d);
    for (int w : next[std::size_t(v)]) {
      const double dw = d + (V.row(v) - V.row(w)).norm();
      if (dw < distance_[std::size_t(w)]) {
        distance_[std::size_t(w)] = dw;
        queue.push({dw, w});
      }
    }
  }
}

std::vector<int> LimbRings::ring(double d, double half_width) const {
  std::vector<int> out;
  for (int v : reached_)
    if (std::abs(distance_[std::size_t(v)] - d) <= half_width) out.push_back(v);
  return out;
}

Vec LimbRings::centre(double d, double half_width) const {
  Vec sum = Vec::Zero();
  const std::vector<int> r = ring(d, half_width);
  for (int v : r) sum += V_.row(v).transpose();
  return r.empty() ? sum : Vec(sum / double(r.size()));
}

Vec LimbRings::axis(double d, double half_width) const {
  const Vec a = centre(std::max(0.0, d - 2.0 * half_width), half_width),
            b = centre(std::min(length_, d + 2.0 * half_width), half_width);
  return (b - a).norm() > 0.0 ? Vec((b - a).normalized()) : Vec::UnitX();
}

double LimbRings::radius(double d, double half_width) const {
  const Vec c = centre(d, half_width), u = axis(d, half_width);
  double r = 0.0;
  for (int v : ring(d, half_width)) {
    const Vec p = V_.row(v).transpose() - c;
    r = std::max(r, (p - p.dot(u) * u).norm());
  }
  return r;
}

}  // namespace registration::detail
