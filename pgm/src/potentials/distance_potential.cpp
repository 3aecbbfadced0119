#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "kd_boxes.hpp"
#include "message_common.hpp"
#include "pgm/potentials.hpp"

namespace pgm {

namespace {

using Points = std::vector<DistancePotential::Point>;

void check_points(const Points& points, const char* which) {
  if (points.empty()) throw ModelError(std::string("a distance potential needs ") + which);
  for (std::size_t i = 0; i < points.size(); ++i)
    for (double c : points[i])
      if (!std::isfinite(c))
        throw ModelError(std::string("distance potential: ") + which + " point " +
                         std::to_string(i) + " has a non-finite coordinate");
}

// Centres both sets on the middle of their joint bounding box: smaller coordinates make the
// float rounding of the dense kernel (relative to the coordinates) smaller.
void centre(Points& rows, Points& cols) {
  DistancePotential::Point lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (const Points* set : {&rows, &cols})
    for (const auto& p : *set)
      for (std::size_t a = 0; a < 3; ++a)
        lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
  for (Points* set : {&rows, &cols})
    for (auto& p : *set)
      for (std::size_t a = 0; a < 3; ++a) p[a] -= 0.5 * (lo[a] + hi[a]);
}

MessageKernel pick(MessageKernel requested, int n_src) {
  if (requested != MessageKernel::Auto) return requested;
  return n_src >= DistancePotential::kSpatialMinStates ? MessageKernel::Spatial
                                                       : MessageKernel::DenseSimd;
}

}  // namespace

DistancePotential::DistancePotential(std::vector<Point> row_points, std::vector<Point> col_points,
                                     GaussianProfile profile)
    : profile_(profile) {
  detail::check_profile(profile);
  check_points(row_points, "row points");
  check_points(col_points, "column points");
  if (row_points.size() > std::size_t(std::numeric_limits<int>::max()) ||
      col_points.size() > std::size_t(std::numeric_limits<int>::max()))
    throw ModelError("distance potential: too many points");
  centre(row_points, col_points);
  rows_ = std::make_unique<const detail::PointTree>(row_points);
  cols_ = std::make_unique<const detail::PointTree>(col_points);
}

DistancePotential::~DistancePotential() = default;

int DistancePotential::rows() const {
  return rows_->size();
}
int DistancePotential::cols() const {
  return cols_->size();
}

double DistancePotential::log_psi(int i, int j) const {
  const auto a = std::size_t(i), b = std::size_t(j);
  return profile_(detail::point_distance(rows_->x[a], rows_->y[a], rows_->z[a], cols_->x[b],
                                         cols_->y[b], cols_->z[b]));
}

MessageKernel DistancePotential::message(Direction dir, Semiring semiring,
                                         std::span<const double> in, std::span<double> out,
                                         const MessageOptions& options) const {
  detail::check_message_sizes(*this, dir, in, out);
  detail::check_target_weights(options, out.size());
  const bool forward = dir == Direction::RowToCol;
  const detail::PointTree& src = forward ? *rows_ : *cols_;
  const detail::PointTree& dst = forward ? *cols_ : *rows_;
  const MessageKernel kernel = pick(options.kernel, src.size());
  switch (kernel) {
    case MessageKernel::Reference:
      reference_message(*this, dir, semiring, in, out);
      break;
    case MessageKernel::DenseSimd:
      detail::dense_simd_message(src, dst, profile_, semiring, in, out, {}, options.sum_tolerance);
      break;
    case MessageKernel::Spatial:
      detail::spatial_message(src, dst, profile_, semiring, in, out, {}, options.sum_tolerance,
                              options.sum_absolute_tolerance, options.target_weights);
      break;
    default:
      detail::throw_unsupported(*this, kernel);
  }
  return kernel;
}

MessageKernel DistancePotential::max_message_with_argmax(Direction dir, std::span<const double> in,
                                                         std::span<double> out,
                                                         std::span<int> argmax,
                                                         const MessageOptions& options) const {
  detail::check_message_sizes(*this, dir, in, out);
  if (argmax.size() != out.size())
    throw ModelError("distance potential: the argmax needs one entry per target state");
  const bool forward = dir == Direction::RowToCol;
  const detail::PointTree& src = forward ? *rows_ : *cols_;
  const detail::PointTree& dst = forward ? *cols_ : *rows_;
  const MessageKernel kernel = pick(options.kernel, src.size());
  switch (kernel) {
    case MessageKernel::DenseSimd:
      detail::dense_simd_message(src, dst, profile_, Semiring::Max, in, out, argmax, 0.0);
      break;
    case MessageKernel::Spatial:
      detail::spatial_message(src, dst, profile_, Semiring::Max, in, out, argmax, 0.0);
      break;
    default:
      detail::throw_unsupported(*this, kernel);
  }
  return kernel;
}

}  // namespace pgm
