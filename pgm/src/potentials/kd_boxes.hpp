#pragma once
// A point set for DistancePotential: coordinates by state (double and float, structure of
// arrays) and a k-d tree of bounding boxes over the points, sorted so that every box owns a
// contiguous run of tree slots. Built once per potential; read-only afterwards.

#include <array>
#include <cmath>
#include <span>
#include <vector>

#include "pgm/potentials.hpp"

namespace pgm::detail {

struct PointTree {
  static constexpr int kLeafSize = 16;

  struct Box {
    std::array<double, 3> lo, hi;
    int begin, end;             // tree slots [begin, end)
    int left = -1, right = -1;  // children; -1 in a leaf
    int leaf = -1;              // index in `leaves`; -1 for an inner box
  };

  // A leaf's points in a frame along their principal axes, for bounds that follow a smooth
  // message across the leaf: every point p of the leaf has |axis[k] . (p - centre)| <= half[k],
  // and |p - centre| <= radius.
  struct LeafFrame {
    std::array<double, 3> centre;
    std::array<std::array<double, 3>, 3> axis;  // orthonormal
    std::array<double, 3> half;
    double radius;
  };

  // `points` already centred on the origin shared with the other point set.
  explicit PointTree(const std::vector<DistancePotential::Point>& points);

  int size() const { return static_cast<int>(x.size()); }

  std::vector<double> x, y, z;     // by state
  std::vector<float> fx, fy, fz;   // by state, rounded to float for the dense kernel
  double max_abs = 0.0;            // the largest |coordinate|, for float error bounds
  std::vector<int> order;          // tree slot -> state
  std::vector<double> tx, ty, tz;  // by tree slot
  std::vector<Box> boxes;          // preorder: children after their parent; boxes[0] is the root
  std::vector<int> leaves;         // the leaf boxes in preorder, so neighbours are close in space
  std::vector<LeafFrame> frames;   // by leaf
  std::vector<std::array<double, 3>> local;  // by tree slot: axis[k] . (p - centre) of its leaf
};

// |p - q| for double coordinates, written once so every kernel rounds exactly like log_psi.
inline double point_distance(double px, double py, double pz, double qx, double qy, double qz) {
  const double dx = px - qx, dy = py - qy, dz = pz - qz;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

// The kernels: out[t] over the target states of `dst` from the source states of `src` (both
// kernels handle any number of live sources; argmax may be empty). The spatial kernel takes
// MessageOptions' sum_absolute_tolerance and target_weights.
void dense_simd_message(const PointTree& src, const PointTree& dst, const GaussianProfile& f,
                        Semiring semiring, std::span<const double> in, std::span<double> out,
                        std::span<int> argmax, double sum_tolerance);
void spatial_message(const PointTree& src, const PointTree& dst, const GaussianProfile& f,
                     Semiring semiring, std::span<const double> in, std::span<double> out,
                     std::span<int> argmax, double sum_tolerance, double absolute_tolerance = 0.0,
                     std::span<const double> weights = {});

}  // namespace pgm::detail
