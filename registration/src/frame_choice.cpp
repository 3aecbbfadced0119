#include "registration/frame_choice.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "pgm/error.hpp"

namespace registration {

namespace {

// Column of each marker-set marker in the trial, or -1.
std::vector<int> columns(const MarkerTrial& trial, const MarkerSet& set) {
  std::vector<int> col(set.size(), -1);
  for (std::size_t m = 0; m < set.size(); ++m) col[m] = trial.find(set.marker(int(m)));
  return col;
}

bool seen(const MarkerTrial& trial, std::size_t frame, int col) {
  return col >= 0 && trial.valid[frame][std::size_t(col)] &&
         trial.frames[frame].col(col).allFinite();
}

double flexion(const MarkerTrial& trial, std::size_t frame, const MarkerSet& set,
               const std::vector<int>& col) {
  double total = 0.0;
  for (const auto& limb : set.limbs()) {
    const int a = col[std::size_t(limb[0])], j = col[std::size_t(limb[1])],
              b = col[std::size_t(limb[2])];
    if (!seen(trial, frame, a) || !seen(trial, frame, j) || !seen(trial, frame, b)) return -1.0;
    const Eigen::Vector3d u = trial.frames[frame].col(a) - trial.frames[frame].col(j);
    const Eigen::Vector3d v = trial.frames[frame].col(b) - trial.frames[frame].col(j);
    const double c = u.dot(v) / (u.norm() * v.norm());
    if (!std::isfinite(c)) return -1.0;  // two markers on one spot
    total += std::numbers::pi - std::acos(std::clamp(c, -1.0, 1.0));
  }
  return total;
}

}  // namespace

double limb_flexion(const MarkerTrial& trial, std::size_t frame, const MarkerSet& set) {
  if (frame >= trial.num_frames()) throw pgm::Error("limb_flexion: frame out of range");
  return flexion(trial, frame, set, columns(trial, set));
}

std::size_t least_flexion_frame(const MarkerTrial& trial, const MarkerSet& set) {
  if (trial.num_frames() == 0) throw pgm::Error("the marker file has no frames");
  const std::vector<int> col = columns(trial, set);
  std::size_t best = trial.num_frames(), most_seen_frame = 0;
  double best_flexion = INFINITY;
  std::size_t most_seen = 0;
  for (std::size_t f = 0; f < trial.num_frames(); ++f) {
    if (!set.limbs().empty()) {
      const double x = flexion(trial, f, set, col);
      if (x >= 0.0 && x < best_flexion) best_flexion = x, best = f;
    }
    std::size_t n = 0;
    for (int c : col) n += seen(trial, f, c);
    if (n > most_seen) most_seen = n, most_seen_frame = f;
  }
  return best < trial.num_frames() ? best : most_seen_frame;
}

}  // namespace registration
