// The spatial kernel: boxes of the source points bound in[s] + f(|p_s - q|) over many sources at
// once, so the search skips every group of sources that cannot matter. Exact for max-product.
//
// Targets are taken in groups (boxes of the target tree with at most kGroupSize points), groups
// in runs of kGroupsPerRun neighbours. For each group:
//   1. Every target gets a lower bound on its max from a few seed sources: the argmaxes of the
//      previous group of the run (neighbours in space, so nearly optimal), or at the start of a
//      run the exact argmax of one target by a depth-first search.
//   2. One walk of the source tree, with box-to-box distance bounds, keeps the source leaves that
//      may beat the smallest of those lower bounds for some target of the group.
//   3. Each leaf of the group (a block of at most kLeafSize targets) narrows that list with a
//      ball around its targets and their lower bounds (leaf_bounds), in one vector loop.
//   4. Each target bounds the remaining source leaves against itself, tightly (leaf_bounds), in
//      one vector loop, and evaluates only those whose bound beats its best so far.
// Sum-product first finds each target's max m that way, then repeats steps 2 to 4 with a floor
// below m: a source left out at step 2 or 3 lies below m - log(2 n / tol), a leaf left out at
// step 4 below m - log(2 L / tol) (L sources in the target's candidate leaves), so what is
// dropped adds up to at most tol times the max term, hence tol times the sum. Every term of an
// evaluated leaf is kept. A run depends only on its own groups, so results do not depend on the
// number of threads.

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <memory>

#include "../infer/log_kernels.hpp"
#include "../vector_math.hpp"
#include "kd_boxes.hpp"
#include "message_common.hpp"

namespace pgm::detail {

namespace {

using Box = PointTree::Box;

constexpr int kLeaf = PointTree::kLeafSize;
constexpr int kGroupSize = 8 * kLeaf;
constexpr int kGroupsPerRun = 4;
// Distances from rounded coordinates are widened by this relative margin, so that rounding never
// lets a bound fall below a value it must cover.
constexpr double kWiden = 1e-12;

// The profile's maximum over distances in [rmin, rmax], widened: f peaks at r = a.
// `neg_c` is a little above -1 / (2 delta^2), so the product is never below the profile's value.
// Selects only (both sides computed), so that loops over it vectorise.
inline double profile_bound_r(double a, double neg_c, double rmin, double rmax) {
  rmin *= 1.0 - kWiden;
  rmax *= 1.0 + kWiden;
  const double below = a - rmin, above = a - rmax;
  const double s = a < rmin ? below : (a > rmax ? above : 0.0);
  return neg_c * (s * s);
}
// The same over [sqrt(near2), sqrt(far2)].
inline double profile_bound(double a, double neg_c, double near2, double far2) {
  return profile_bound_r(a, neg_c, std::sqrt(near2), std::sqrt(far2));
}

// What the bounds read about one source leaf in one call, a row of kFields doubles: the max of
// `in` over it, its frame (kd_boxes.hpp), a plane in the frame that `in` never exceeds,
// in[s] <= top + slope . local[s] for every live source s, and its number of live sources.
enum Field {
  kMaxIn,
  kCX,
  kCY,
  kCZ,
  kE00,
  kE01,
  kE02,
  kE10,
  kE11,
  kE12,
  kE20,
  kE21,
  kE22,
  kH0,
  kH1,
  kH2,
  kRadius,
  kTop,
  kB0,
  kB1,
  kB2,
  kLive,
  kFields
};

// The plane of one leaf: a least-squares fit of the live entries along the frame's axes, raised
// until no entry lies above it. Any slope gives a valid plane; the fit makes it hug a smooth
// message, as BP's messages are across a few centimetres.
void fit_plane(const PointTree& src, const Box& box, std::span<const double> in, double* row) {
  Eigen::Vector3d beta = Eigen::Vector3d::Zero(), mean = Eigen::Vector3d::Zero();
  auto local = [&](int k) { return Eigen::Vector3d(src.local[std::size_t(k)].data()); };
  int n = 0;
  double mean_in = 0.0;
  for (int k = box.begin; k < box.end; ++k)
    if (in[std::size_t(k)] != kNegInf) ++n, mean_in += in[std::size_t(k)], mean += local(k);
  if (n >= 4) {
    mean_in /= n;
    mean /= n;
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    Eigen::Vector3d cross = Eigen::Vector3d::Zero();
    for (int k = box.begin; k < box.end; ++k) {
      if (in[std::size_t(k)] == kNegInf) continue;
      const Eigen::Vector3d y = local(k) - mean;
      scatter += y * y.transpose();
      cross += y * (in[std::size_t(k)] - mean_in);
    }
    // A little ridge keeps the slope across a flat leaf's thin axis small.
    scatter.diagonal().array() += 1e-6 * scatter.trace() + 1e-300;
    beta = scatter.ldlt().solve(cross);
  }
  double top = kNegInf;
  for (int k = box.begin; k < box.end; ++k)
    if (in[std::size_t(k)] != kNegInf) top = std::max(top, in[std::size_t(k)] - beta.dot(local(k)));
  if (!(std::abs(top) < INFINITY) || !beta.allFinite()) {  // overflow: the flat plane at max in
    beta.setZero();
    top = row[kMaxIn];
  }
  row[kTop] = top;
  row[kB0] = beta[0], row[kB1] = beta[1], row[kB2] = beta[2];
}

// Per call: `in` by source tree slot, and per box the max of `in` and the number of live
// sources, bottom-up; per leaf its row.
struct Sources {
  std::vector<double> in, max_in;
  std::vector<int> live;
  std::vector<double> rows;  // kFields per leaf

  Sources(const PointTree& src, std::span<const double> by_state) {
    in.resize(src.order.size());
    for (std::size_t k = 0; k < src.order.size(); ++k) in[k] = by_state[std::size_t(src.order[k])];
    max_in.assign(src.boxes.size(), kNegInf);
    live.assign(src.boxes.size(), 0);
    for (std::size_t i = src.boxes.size(); i-- > 0;) {
      const Box& box = src.boxes[i];
      if (box.left < 0) {
        for (int k = box.begin; k < box.end; ++k) {
          const double v = in[std::size_t(k)];
          if (v == kNegInf) continue;
          max_in[i] = std::max(max_in[i], v);
          ++live[i];
        }
      } else {
        const auto l = std::size_t(box.left), r = std::size_t(box.right);
        max_in[i] = std::max(max_in[l], max_in[r]);
        live[i] = live[l] + live[r];
      }
    }
    rows.resize(src.leaves.size() * kFields);
    const int n_leaves = static_cast<int>(src.leaves.size());
    // Each leaf's row depends on that leaf alone.
#pragma omp parallel for schedule(static) if (n_leaves > 256)
    for (int li = 0; li < n_leaves; ++li) {
      const auto l = std::size_t(li);
      const auto b = std::size_t(src.leaves[l]);
      const Box& box = src.boxes[b];
      const PointTree::LeafFrame& f = src.frames[l];
      double* row = &rows[l * kFields];
      const double fixed[kTop] = {
          max_in[b],    f.centre[0],  f.centre[1],  f.centre[2],  f.axis[0][0], f.axis[0][1],
          f.axis[0][2], f.axis[1][0], f.axis[1][1], f.axis[1][2], f.axis[2][0], f.axis[2][1],
          f.axis[2][2], f.half[0],    f.half[1],    f.half[2],    f.radius};
      std::copy(fixed, fixed + kTop, row);
      row[kLive] = live[b];
      if (live[b] > 0) fit_plane(src, box, in, row);
    }
  }
};

// Everything the vector loops read, as plain pointers and values.
struct Geometry {
  const double *sx, *sy, *sz, *in;  // sources by slot
  double a, denom, neg_c;           // profile: a, 2 delta^2, and the bound's factor
  double inv_delta2;                // 1 / delta^2
};

// Source leaves in chunks of kLanes, each chunk a small table of fields x lanes: the bound
// loops vectorise across the lanes, and a leaf's fields stay on one or two cache lines apart.
// Room for every leaf is made once, so adding one is a plain copy; a chunk is zeroed when first
// used, not the room up front (first touching memory costs page faults, and most goes unused).
constexpr std::size_t kLanes = 8;

class Columns {
 public:
  explicit Columns(std::size_t capacity)
      : leaf_(capacity),
        begin_(capacity),
        end_(capacity),
        data_(
            std::make_unique_for_overwrite<double[]>((capacity / kLanes + 1) * kLanes * kFields)) {}

  std::size_t size() const { return size_; }
  std::size_t chunks() const { return (size_ + kLanes - 1) / kLanes; }
  int leaf(std::size_t j) const { return leaf_[j]; }
  int begin(std::size_t j) const { return begin_[j]; }  // the leaf's source slots
  int end(std::size_t j) const { return end_[j]; }
  void clear() { size_ = 0; }
  void add(int l, const Box& box, const double* row) {
    leaf_[size_] = l;
    begin_[size_] = box.begin;
    end_[size_] = box.end;
    double* at = data_.get() + (size_ / kLanes) * kLanes * kFields + size_ % kLanes;
    if (size_ % kLanes == 0) std::fill_n(at, kLanes * kFields, 0.0);
    for (std::size_t f = 0; f < kFields; ++f) at[f * kLanes] = row[f];
    ++size_;
  }
  // Chunk c: field f of lane l is at chunk(c)[f * kLanes + l].
  const double* chunk(std::size_t c) const { return data_.get() + c * kLanes * kFields; }

 private:
  std::size_t size_ = 0;
  std::vector<int> leaf_, begin_, end_;
  std::unique_ptr<double[]> data_;
};

// The targets a bound covers: every point within `reach` of (x, y, z).
struct Ball {
  double x, y, z, reach;
};

// bound[j] = an upper bound on in[s] + f(|p_s - q|) over the sources s of leaf j and the targets
// q of ball t (for one target, reach 0): the smaller of
//   box:   max in + the profile's max over the distances from the ball to the leaf's box;
//   plane: with v = centre - t, r = |v|, u = v / r, over the ball f(|p - q|) <= F(|p - t|) where
//          F is f with its peak widened to [a - reach, a + reach]. Where every point p of the
//          leaf is at least a' = a + reach from t, F(|p - t|) = f'(|p - t|) (the profile with
//          a') is concave in p, so below its tangent plane at the centre; where every point is
//          within a' = a - reach of t, |p - t| <= R + u . (p - centre) with R = r + radius^2 /
//          (2 r), and F = f' rises. Either way (R = r in the first case)
//              F(|p - t|) <= f'(R) - ((R - a') / delta^2) u . (p - centre),
//          so with `in` under its plane,
//              value <= top + f'(R) + sum_k |slope_k - ((R - a') / delta^2) u . axis_k| half_k.
// The plane bound is tight where `in` and f tilt against each other across the leaf, as they do
// around each target's best sources. A relative margin covers the rounding of its terms.
PGM_VECTOR_CLONES
void leaf_bounds(const Columns& c, const Geometry& g, const Ball& t, double* __restrict bound) {
  const double a = g.a, qx = t.x, qy = t.y, qz = t.z, reach = t.reach;
  const double a_out = a + reach, a_in = a - reach;
  for (std::size_t ch = 0; ch < c.chunks(); ++ch) {
    const double* x = c.chunk(ch);
    double* out = bound + ch * kLanes;
    for (std::size_t l = 0; l < kLanes; ++l) {
      auto at = [&](Field f) { return x[std::size_t(f) * kLanes + l]; };
      const double box = at(kMaxIn);  // where the plane does not apply, f <= 0 still does
      const double vx = at(kCX) - qx, vy = at(kCY) - qy, vz = at(kCZ) - qz;
      const double r = std::sqrt(vx * vx + vy * vy + vz * vz);
      const double inv = 1.0 / r;  // inf at r = 0, where the plane comes out NaN and is not used
      const double rho = at(kRadius);
      const bool outside = r - rho >= a_out;
      const double r_in = r + 0.5 * rho * rho * inv;
      const bool inside = r_in + rho <= a_in;
      const double R = outside ? r : r_in, peak = outside ? a_out : a_in;
      const double tilt = (R - peak) * g.inv_delta2, s = R - peak;
      const double f_R = g.neg_c * (s * s);
      const double ux = vx * inv, uy = vy * inv, uz = vz * inv;
      const double w0 = at(kB0) - tilt * (ux * at(kE00) + uy * at(kE01) + uz * at(kE02));
      const double w1 = at(kB1) - tilt * (ux * at(kE10) + uy * at(kE11) + uz * at(kE12));
      const double w2 = at(kB2) - tilt * (ux * at(kE20) + uy * at(kE21) + uz * at(kE22));
      const double lean = std::abs(w0) * at(kH0) + std::abs(w1) * at(kH1) + std::abs(w2) * at(kH2);
      const double scale =
          std::abs(at(kTop)) + std::abs(f_R) +
          (std::abs(at(kB0)) + std::abs(at(kB1)) + std::abs(at(kB2)) + std::abs(tilt)) * rho;
      const double plane = at(kTop) + f_R + lean + 1e-9 * scale;
      out[l] = ((outside | inside) & (plane < box)) ? plane : box;
    }
  }
}

// v gets in[s] + f(|p_s - q|) for the slots s of [begin[i], end[i]), i < n, one range after the
// other. Exact: with the very operations of DistancePotential::log_psi (so the values are the
// reference's, bit for bit), as a max needs (its argmax); otherwise with a multiplication for the
// division, within an ulp, which is all a sum needs (and about 10% faster a sum-product tree on
// AVX2, where the division is what these loops wait on).
template <bool kExact>
inline void leaf_values(const Geometry& g, const int* begin, const int* end, std::size_t n,
                        double qx, double qy, double qz, double* __restrict v) {
  const double neg_inv_denom = -1.0 / g.denom;
  for (std::size_t i = 0; i < n; ++i) {
    const double *sx = g.sx + begin[i], *sy = g.sy + begin[i], *sz = g.sz + begin[i],
                 *in = g.in + begin[i];
    const int m = end[i] - begin[i];
    for (int k = 0; k < m; ++k) {
      const double dx = sx[k] - qx, dy = sy[k] - qy, dz = sz[k] - qz;
      const double s = g.a - std::sqrt(dx * dx + dy * dy + dz * dz);
      v[k] = in[k] + (kExact ? -(s * s) / g.denom : (s * s) * neg_inv_denom);
    }
    v += m;
  }
}

PGM_VECTOR_CLONES
void values(const Geometry& g, const int* begin, const int* end, std::size_t n, double qx,
            double qy, double qz, double* __restrict v) {
  leaf_values<true>(g, begin, end, n, qx, qy, qz, v);
}

// The exact values of the slots in [begin, end).
PGM_VECTOR_CLONES
void values(const Geometry& g, int begin, int end, double qx, double qy, double qz,
            double* __restrict v) {
  leaf_values<true>(g, &begin, &end, 1, qx, qy, qz, v);
}

PGM_VECTOR_CLONES
void sum_terms(const Geometry& g, const int* begin, const int* end, std::size_t n, double qx,
               double qy, double qz, double* __restrict v) {
  leaf_values<false>(g, begin, end, n, qx, qy, qz, v);
}

// Raises (best, arg) by the values v[0, n) of slots first, first + 1, ...
inline void take_max(const double* v, int n, int first, double& best, int& arg) {
  for (int k = 0; k < n; ++k)
    if (v[k] > best) best = v[k], arg = first + k;
}

// The exact max for one target by a depth-first search from scratch: seeds the first group of a
// run.
int search_one(const PointTree& src, const Sources& st, const Geometry& g, double qx, double qy,
               double qz, std::vector<int>& stack) {
  const double q[3] = {qx, qy, qz};
  auto bound = [&](int b) {
    const double m = st.max_in[std::size_t(b)];
    if (m == kNegInf) return kNegInf;
    const Box& box = src.boxes[std::size_t(b)];
    double near2 = 0.0, far2 = 0.0;
    for (std::size_t d = 0; d < 3; ++d) {
      const double gap = std::max({box.lo[d] - q[d], q[d] - box.hi[d], 0.0});
      const double reach = std::max(q[d] - box.lo[d], box.hi[d] - q[d]);
      near2 += gap * gap;
      far2 += reach * reach;
    }
    return m + profile_bound(g.a, g.neg_c, near2, far2);
  };
  double best = kNegInf, v[kLeaf];
  int arg = -1;
  stack.assign(1, 0);
  while (!stack.empty()) {
    const int b = stack.back();
    stack.pop_back();
    if (!(bound(b) > best)) continue;
    const Box& box = src.boxes[std::size_t(b)];
    if (box.left < 0) {
      values(g, box.begin, box.end, qx, qy, qz, v);
      take_max(v, box.end - box.begin, box.begin, best, arg);
      continue;
    }
    // The more promising child last, so it is searched first.
    const bool left_first = bound(box.left) >= bound(box.right);
    stack.push_back(left_first ? box.right : box.left);
    stack.push_back(left_first ? box.left : box.right);
  }
  return arg;
}

// A group of targets: a box of the target tree and its leaves [first_leaf, end_leaf).
struct Group {
  int box, first_leaf, end_leaf;
};

std::vector<Group> target_groups(const PointTree& dst) {
  std::vector<Group> groups;
  std::vector<int> stack{0};
  int next_leaf = 0;
  while (!stack.empty()) {
    const int b = stack.back();
    stack.pop_back();
    const Box& box = dst.boxes[std::size_t(b)];
    if (box.end - box.begin > kGroupSize && box.left >= 0) {
      stack.push_back(box.right);
      stack.push_back(box.left);
      continue;
    }
    // Preorder: the leaves under this box are the next ones in dst.leaves.
    int end = next_leaf;
    while (end < int(dst.leaves.size()) &&
           dst.boxes[std::size_t(dst.leaves[std::size_t(end)])].begin < box.end)
      ++end;
    groups.push_back({b, next_leaf, end});
    next_leaf = end;
  }
  return groups;
}

class GroupSearch {
 public:
  GroupSearch(const PointTree& src, const PointTree& dst, const Sources& st, const Geometry& g)
      : src_(src),
        dst_(dst),
        st_(st),
        g_(g),
        group_(src.leaves.size()),
        block_(src.leaves.size()),
        // Written before read, so not zeroed (see Columns).
        bound_(std::make_unique_for_overwrite<double[]>(src.leaves.size() + kLanes)),
        terms_(std::make_unique_for_overwrite<double[]>(src.order.size())),
        begin_(src.leaves.size()),
        end_(src.leaves.size()) {}

  // Pass 1: into best_ and arg_, the exact max of every target of the group whose max may reach
  // its floor (floor - weight; -inf without a floor, +inf for a target of weight -inf, which is
  // not wanted), a lower bound for the others; and the next group's seeds.
  void maximise(const Group& group, bool first, std::span<const double> weights, double floor) {
    const Box& gb = dst_.boxes[std::size_t(group.box)];
    t0_ = gb.begin;
    const auto nt = std::size_t(gb.end - gb.begin);
    if (first) seeds_.clear();  // a run depends on its own groups alone, whatever the thread
    best_.assign(nt, kNegInf);
    arg_.assign(nt, -1);
    floor_.assign(nt, floor);
    if (!weights.empty())
      for (std::size_t i = 0; i < nt; ++i) {
        const double w = weights[std::size_t(dst_.order[std::size_t(t0_) + i])];
        floor_[i] = w == kNegInf ? INFINITY : floor - w;
      }
    const auto wanted =
        std::find_if(floor_.begin(), floor_.end(), [](double f) { return f != INFINITY; });
    if (wanted == floor_.end()) return;
    // Where no source can reach any target's floor, every target stays -inf, a lower bound.
    if (floor != kNegInf) {
      collect(gb, *std::min_element(floor_.begin(), floor_.end()));
      if (group_.size() == 0) return;
    }
    if (seeds_.empty()) {
      const auto k = std::size_t(t0_ + (wanted - floor_.begin()));
      seeds_.assign(1, search_one(src_, st_, g_, dst_.tx[k], dst_.ty[k], dst_.tz[k], stack_));
    }
    seed();
    collect(gb, lowest_bar(0, int(nt), false, 0.0));
    for (int l = group.first_leaf; l < group.end_leaf; ++l) {
      const Box& tb = dst_.boxes[std::size_t(dst_.leaves[std::size_t(l)])];
      const double bar = lowest_bar(tb.begin - t0_, tb.end - t0_, false, 0.0);
      if (bar == INFINITY) continue;
      narrow(tb, bar);
      for (int t = tb.begin; t < tb.end; ++t)
        if (floor_[std::size_t(t - t0_)] != INFINITY) improve(t);
    }
    seeds_.clear();
    for (int a : arg_)
      if (a >= 0) seeds_.push_back(a);
    std::sort(seeds_.begin(), seeds_.end());
    seeds_.erase(std::unique(seeds_.begin(), seeds_.end()), seeds_.end());
  }

  // Pass 2 (Sum), after pass 1: best_ becomes each target's log-sum over the terms above both its
  // max - log(2 L / tol) and its floor; a target whose max is below its floor keeps the lower
  // bound pass 1 left it (its seeds' best, or -inf).
  void add_up(const Group& group, double tol) {
    const double cut = sum_cutoff(2 * std::size_t(st_.live[0]), tol);
    const double lowest = lowest_bar(0, int(best_.size()), true, cut);
    if (lowest == INFINITY) return;
    collect(dst_.boxes[std::size_t(group.box)], lowest);
    for (int l = group.first_leaf; l < group.end_leaf; ++l) {
      const Box& tb = dst_.boxes[std::size_t(dst_.leaves[std::size_t(l)])];
      const double bar = lowest_bar(tb.begin - t0_, tb.end - t0_, true, cut);
      if (bar == INFINITY) continue;
      narrow(tb, bar);
      for (int t = tb.begin; t < tb.end; ++t) {
        const auto i = std::size_t(t - t0_);
        if (floor_[i] != INFINITY && best_[i] >= floor_[i])
          best_[i] += std::log(sum(t, best_[i], tol, floor_[i]));
      }
    }
  }

  void write(std::span<double> out, std::span<int> argmax) const {
    for (std::size_t i = 0; i < best_.size(); ++i) {
      const auto t = std::size_t(dst_.order[std::size_t(t0_) + i]);
      out[t] = floor_[i] == INFINITY ? kNegInf : best_[i];
      if (!argmax.empty()) argmax[t] = arg_[i] < 0 ? -1 : src_.order[std::size_t(arg_[i])];
    }
  }

 private:
  // The lowest bar among slots [t0_ + i, t0_ + end) that a source term must pass to matter:
  // for the max the larger of a target's best so far and its floor; for the sum the
  // larger of its max - cut and its floor, over targets whose max reached the floor. +inf when
  // no target of the range needs a term.
  double lowest_bar(int i, int end, bool summing, double cut) const {
    double low = INFINITY;
    for (; i < end; ++i) {
      const double f = floor_[std::size_t(i)], b = best_[std::size_t(i)];
      if (f == INFINITY || (summing && b < f)) continue;
      low = std::min(low, std::max(summing ? b - cut : b, f));
    }
    return low;
  }

  // Lower bounds for every wanted target of the group from the seed sources, in one vector loop
  // each.
  void seed() {
    const auto nt = best_.size();
    seed_x_.clear(), seed_y_.clear(), seed_z_.clear(), seed_in_.clear();
    for (int s : seeds_) {
      const auto k = std::size_t(s);
      seed_x_.push_back(src_.tx[k]), seed_y_.push_back(src_.ty[k]), seed_z_.push_back(src_.tz[k]);
      seed_in_.push_back(st_.in[k]);
    }
    Geometry sg = g_;
    sg.sx = seed_x_.data(), sg.sy = seed_y_.data(), sg.sz = seed_z_.data(), sg.in = seed_in_.data();
    const int ns = int(seeds_.size());
    v_.resize(seeds_.size());
    for (std::size_t i = 0; i < nt; ++i) {
      if (floor_[i] == INFINITY) continue;
      const auto k = std::size_t(t0_) + i;
      values(sg, 0, ns, dst_.tx[k], dst_.ty[k], dst_.tz[k], v_.data());
      int at = -1;
      take_max(v_.data(), ns, 0, best_[std::size_t(i)], at);
      if (at >= 0) arg_[std::size_t(i)] = seeds_[std::size_t(at)];
    }
  }

  // group_: the source leaves that may exceed `floor` for some point of box tb.
  void collect(const Box& tb, double floor) {
    group_.clear();
    stack_.assign(1, 0);
    while (!stack_.empty()) {
      const int b = stack_.back();
      stack_.pop_back();
      const double m = st_.max_in[std::size_t(b)];
      if (m == kNegInf) continue;
      const Box& sb = src_.boxes[std::size_t(b)];
      double near2 = 0.0, far2 = 0.0;
      for (std::size_t d = 0; d < 3; ++d) {
        const double gap = std::max({sb.lo[d] - tb.hi[d], tb.lo[d] - sb.hi[d], 0.0});
        const double reach = std::max(tb.hi[d] - sb.lo[d], sb.hi[d] - tb.lo[d]);
        near2 += gap * gap;
        far2 += reach * reach;
      }
      if (!(m + profile_bound(g_.a, g_.neg_c, near2, far2) > floor)) continue;
      if (sb.left < 0) {
        group_.add(sb.leaf, sb, &st_.rows[std::size_t(sb.leaf) * kFields]);
        continue;
      }
      stack_.push_back(sb.right);
      stack_.push_back(sb.left);
    }
  }

  // block_: the leaves of group_ that may exceed `floor` for some point of box tb.
  void narrow(const Box& tb, double floor) {
    double reach2 = 0.0;
    for (std::size_t d = 0; d < 3; ++d)
      reach2 += 0.25 * (tb.hi[d] - tb.lo[d]) * (tb.hi[d] - tb.lo[d]);
    const Ball ball{0.5 * (tb.lo[0] + tb.hi[0]), 0.5 * (tb.lo[1] + tb.hi[1]),
                    0.5 * (tb.lo[2] + tb.hi[2]), std::sqrt(reach2) * (1.0 + kWiden)};
    leaf_bounds(group_, g_, ball, bound_.get());
    block_.clear();
    for (std::size_t j = 0; j < group_.size(); ++j)
      if (bound_[j] > floor)
        block_.add(group_.leaf(j),
                   src_.boxes[std::size_t(src_.leaves[std::size_t(group_.leaf(j))])],
                   &st_.rows[std::size_t(group_.leaf(j)) * kFields]);
  }

  // Raises target slot t's best to the exact max over block_ when that reaches its floor:
  // evaluates every leaf whose bound beats both the best so far (the seeds' value, nearly always
  // close) and the floor, then takes the max.
  void improve(int t) {
    const auto k = std::size_t(t);
    const double qx = dst_.tx[k], qy = dst_.ty[k], qz = dst_.tz[k];
    double& best = best_[std::size_t(t - t0_)];
    leaf_bounds(block_, g_, {qx, qy, qz, 0.0}, bound_.get());
    const std::size_t n = select_leaves(std::max(best, floor_[std::size_t(t - t0_)]));
    if (n == 0) return;
    values(g_, begin_.data(), end_.data(), n, qx, qy, qz, terms_.get());
    const std::size_t n_values = std::size_t(total_);
    const double m = run_max(terms_.get(), n_values);
    if (!(m > best)) return;
    best = m;
    std::size_t at = 0;
    while (terms_[at] != m) ++at;
    for (std::size_t i = 0;; ++i) {  // the slot of value `at`
      const auto len = std::size_t(end_[i] - begin_[i]);
      if (at < len) {
        arg_[std::size_t(t - t0_)] = begin_[i] + int(at);
        return;
      }
      at -= len;
    }
  }

  // The sum of exp(value - m) over block_'s sources, leaving out leaves below both
  // m - log(2 L / tol) and the target's floor.
  double sum(int t, double m, double tol, double floor) {
    const auto k = std::size_t(t);
    const double qx = dst_.tx[k], qy = dst_.ty[k], qz = dst_.tz[k];
    leaf_bounds(block_, g_, {qx, qy, qz, 0.0}, bound_.get());
    double live = 0.0;
    for (std::size_t j = 0; j < block_.size(); ++j)
      live += block_.chunk(j / kLanes)[kLive * kLanes + j % kLanes];
    const std::size_t n =
        select_leaves(std::max(m - sum_cutoff(std::size_t(2 * live), tol), floor));
    sum_terms(g_, begin_.data(), end_.data(), n, qx, qy, qz, terms_.get());
    return run_sum_exp(terms_.get(), m, std::size_t(total_));  // dead sources (-inf) add 0
  }

  // The slot ranges of block_'s leaves whose bound is above `floor` (NaN counts as above), into
  // begin_ and end_; their total length into total_.
  std::size_t select_leaves(double floor) {
    std::size_t n = 0;
    total_ = 0;
    for (std::size_t j = 0; j < block_.size(); ++j) {
      if (bound_[j] <= floor) continue;
      begin_[n] = block_.begin(j);
      end_[n++] = block_.end(j);
      total_ += block_.end(j) - block_.begin(j);
    }
    return n;
  }

  const PointTree &src_, &dst_;
  const Sources& st_;
  const Geometry& g_;
  int t0_ = 0;  // the group's first target slot
  std::vector<double> best_;
  std::vector<int> arg_;       // source slots
  std::vector<double> floor_;  // per target slot of the group: the floor less its weight
  std::vector<int> stack_, seeds_;
  std::vector<double> seed_x_, seed_y_, seed_z_, seed_in_, v_;
  Columns group_, block_;
  std::unique_ptr<double[]> bound_, terms_;
  std::vector<int> begin_, end_;
  int total_ = 0;
};

// The floor of the weighted terms, weight + in[s] + f(|p_s - q_t|), that a sum may drop: below
// the largest weighted entry by log(2 n / tol), n the live sources, so that what one target
// drops, weighted, adds up to at most tol / 2 of that entry. The entry is bounded below by the
// weighted max of a few targets (the heaviest and an even spread), each by a tree search.
double sum_floor(const PointTree& src, const PointTree& dst, const Sources& st, const Geometry& g,
                 std::span<const double> weights, double tol) {
  constexpr std::size_t kProbes = 16;
  const std::size_t n = dst.order.size();
  std::vector<std::size_t> probes;  // target slots
  for (std::size_t k = 0; k < kProbes; ++k) probes.push_back(k * n / kProbes);
  auto weight = [&](std::size_t slot) {
    return weights.empty() ? 0.0 : weights[std::size_t(dst.order[slot])];
  };
  if (!weights.empty()) {
    std::size_t heaviest = 0;
    for (std::size_t k = 1; k < n; ++k)
      if (weight(k) > weight(heaviest)) heaviest = k;
    probes.push_back(heaviest);
  }
  double top = kNegInf;
  std::vector<int> stack;
  for (std::size_t k : probes) {
    if (weight(k) == kNegInf) continue;
    const int s = search_one(src, st, g, dst.tx[k], dst.ty[k], dst.tz[k], stack);
    if (s < 0) continue;
    double v = 0.0;
    values(g, s, s + 1, dst.tx[k], dst.ty[k], dst.tz[k], &v);
    top = std::max(top, weight(k) + v);
  }
  return top - sum_cutoff(2 * std::size_t(st.live[0]), tol);
}

}  // namespace

void spatial_message(const PointTree& src, const PointTree& dst, const GaussianProfile& f,
                     Semiring semiring, std::span<const double> in, std::span<double> out,
                     std::span<int> argmax, double sum_tolerance, double absolute_tolerance,
                     std::span<const double> weights) {
  const std::vector<int> live = live_states(in);
  if (live.size() <= std::size_t(kFewLiveSources)) {
    direct_message(live, semiring, in, out, argmax, [&](int s, int t) {
      return f(point_distance(src.x[std::size_t(s)], src.y[std::size_t(s)], src.z[std::size_t(s)],
                              dst.x[std::size_t(t)], dst.y[std::size_t(t)], dst.z[std::size_t(t)]));
    });
    return;
  }
  const Sources sources(src, in);
  const double denom = 2.0 * f.delta * f.delta;
  const Geometry g{
      src.tx.data(), src.ty.data(), src.tz.data(),           sources.in.data(),
      f.a,           denom,         -(1.0 - kWiden) / denom, 1.0 / (f.delta * f.delta)};
  const std::vector<Group> groups = target_groups(dst);
  const int n_groups = static_cast<int>(groups.size());
  const int n_runs = (n_groups + kGroupsPerRun - 1) / kGroupsPerRun;
  const double tol = std::max(0.0, sum_tolerance);
  const double floor = semiring == Semiring::Sum && absolute_tolerance > 0.0
                           ? sum_floor(src, dst, sources, g, weights, absolute_tolerance)
                           : kNegInf;
#pragma omp parallel if (out.size() > 64)
  {
    GroupSearch search(src, dst, sources, g);
#pragma omp for schedule(dynamic, 1)
    for (int r = 0; r < n_runs; ++r)
      for (int i = r * kGroupsPerRun; i < std::min(n_groups, (r + 1) * kGroupsPerRun); ++i) {
        search.maximise(groups[std::size_t(i)], i == r * kGroupsPerRun, weights, floor);
        if (semiring == Semiring::Sum) search.add_up(groups[std::size_t(i)], tol);
        search.write(out, argmax);
      }
  }
}

}  // namespace pgm::detail
