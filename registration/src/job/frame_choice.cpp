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

// Each limb's bend (pi minus the angle at its joint, radians); empty when a limb marker is
// missing or two sit on one spot.
std::vector<double> bends(const MarkerTrial& trial, std::size_t frame, const MarkerSet& set,
                          const std::vector<int>& col) {
  std::vector<double> out;
  for (const auto& limb : set.limbs()) {
    const int a = col[std::size_t(limb[0])], j = col[std::size_t(limb[1])],
              b = col[std::size_t(limb[2])];
    if (!seen(trial, frame, a) || !seen(trial, frame, j) || !seen(trial, frame, b)) return {};
    const Eigen::Vector3d u = trial.frames[frame].col(a) - trial.frames[frame].col(j);
    const Eigen::Vector3d v = trial.frames[frame].col(b) - trial.frames[frame].col(j);
    const double c = u.dot(v) / (u.norm() * v.norm());
    if (!std::isfinite(c)) return {};
    out.push_back(std::numbers::pi - std::acos(std::clamp(c, -1.0, 1.0)));
  }
  return out;
}

double flexion(const MarkerTrial& trial, std::size_t frame, const MarkerSet& set,
               const std::vector<int>& col) {
  if (set.limbs().empty()) return 0.0;
  const std::vector<double> b = bends(trial, frame, set, col);
  if (b.empty()) return -1.0;
  double total = 0.0;
  for (double x : b) total += x;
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

std::vector<std::size_t> diverse_frames(const MarkerTrial& trial, const MarkerSet& set,
                                        std::size_t count) {
  if (trial.num_frames() == 0) throw pgm::Error("the marker file has no frames");
  if (count == 0) throw pgm::Error("diverse_frames: ask for at least one frame");
  const std::vector<int> col = columns(trial, set);
  std::vector<std::size_t> usable;
  std::vector<std::vector<double>> pose;
  if (!set.limbs().empty())
    for (std::size_t f = 0; f < trial.num_frames(); ++f)
      if (auto b = bends(trial, f, set, col); !b.empty()) {
        usable.push_back(f);
        pose.push_back(std::move(b));
      }
  std::vector<std::size_t> chosen;
  if (usable.empty()) {
    // No limb to tell poses apart: evenly spaced frames.
    const std::size_t n = std::min(count, trial.num_frames());
    for (std::size_t k = 0; k < n; ++k) chosen.push_back(k * trial.num_frames() / n);
    return chosen;
  }
  // Farthest-point sampling from the least bent frame: each next frame is the one whose limb
  // bends are farthest (Euclidean, radians) from those of every frame chosen so far.
  std::vector<double> gap(usable.size(), INFINITY);
  std::size_t next = 0;
  for (std::size_t i = 0; i < usable.size(); ++i)
    if (flexion(trial, usable[i], set, col) < flexion(trial, usable[next], set, col)) next = i;
  while (chosen.size() < std::min(count, usable.size())) {
    chosen.push_back(usable[next]);
    for (std::size_t i = 0; i < usable.size(); ++i) {
      double d = 0.0;
      for (std::size_t l = 0; l < pose[i].size(); ++l) d += std::pow(pose[i][l] - pose[next][l], 2);
      gap[i] = std::min(gap[i], d);
    }
    gap[next] = -1.0;  // never again
    next = std::size_t(std::max_element(gap.begin(), gap.end()) - gap.begin());
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

}  // namespace registration
