#include "body_model.hpp"

#include "fit/procrustes.hpp"
#include "fit/turn_grid.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <optional>

namespace registration::detail {
namespace {

using Vec = Eigen::Vector3d;
using Mat = Eigen::Matrix3d;

Mat skew(const Vec& v) {
  Mat m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

Vec log_rotation(const Mat& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Mat exp_rotation(const Vec& w) {
  const double angle = w.norm();
  return angle > 0.0 ? Mat(Eigen::AngleAxisd(angle, w / angle)) : Mat::Identity();
}

class Fitter {
 public:
  Fitter(const BodyFitInput& in, const BodyModelWeights& o) : in_(in), o_(o) {
    const std::size_t n_seg = in.segments->size();
    maps_.resize(n_seg);
    parent_joints_.resize(n_seg);
    for (std::size_t j = 0; j < in.joints.size(); ++j)
      parent_joints_[std::size_t(in.joints[j].segment)].push_back(j);
    offset_ = o.marker_offset;
  }

  BodyFit run() {
    if (!nested_) start();  // a nested fitter's map is set by its caller
    int it = 0;
    for (; it < o_.iterations; ++it)
      if (!step()) break;
    return finish(it);
  }

 private:
  const Eigen::MatrixX3d& P() const { return in_.surface->positions(); }
  const Eigen::MatrixX3d& N() const { return in_.surface->normals(); }
  // The candidate state nearest to x, and a state's point moved out by the marker offset.
  int nearest(const Vec& x) const { return in_.surface->state_of(in_.surface->nearest(x)); }
  Vec q(int row) const { return P().row(row).transpose() + offset_ * N().row(row).transpose(); }
  Vec nearest_q(const Vec& x) const { return q(nearest(x)); }

  // The active joints to a segment's parent (parent active too).
  std::vector<const FitJoint*> joints_of(std::size_t g) const {
    std::vector<const FitJoint*> out;
    for (std::size_t j : parent_joints_[g])
      if (maps_[std::size_t(in_.joints[j].parent)]) out.push_back(&in_.joints[j]);
    return out;
  }

  // The whole frame first as one body: aligned to the trusted starts (the prior markers'
  // answers), then the trunk's markers (the root segment and its children without a joint, the
  // chest) fitted to the skin as one similarity. Then the trunk's segments (no joint with a
  // parent) from it, fitted together, and then each limb and the head from its parent's fit, in
  // tree order.
  void start() {
    const std::vector<int> trunk = trunk_slots();
    SegmentSimilarity whole = trusted_alignment(trunk);
    start_log_scale_ = whole.log_scale;
    whole = fit_alone(whole, trunk);
    for (std::size_t g = 0; g < maps_.size(); ++g)
      if (parent_joints_[g].empty()) start_segment(g, whole);
    for (int it = 0; it < o_.iterations; ++it)
      if (!step()) break;
    for (std::size_t g = 0; g < maps_.size(); ++g)
      if (!parent_joints_[g].empty()) start_segment(g, whole);
    // A limb's inner segments (a joint at each end) stretch along their bone.
    if (o_.stretch_weight > 0.0)
      for (std::size_t g = 0; g < maps_.size(); ++g) {
        const auto proximal = joint_mean(g, false), distal = joint_mean(g, true);
        if (!maps_[g] || !proximal || !distal) continue;
        const Vec bone = (*maps_[g])(*distal) - (*maps_[g])(*proximal);
        if (bone.norm() > 1e-6) maps_[g]->axis = bone.normalized();
      }
  }

  // The similarity taking the trunk's prior markers onto their answers (rotation by Kabsch,
  // scale by the ratio of their spreads): a bent knee says nothing of the body's size. With
  // fewer than three, the input's scale and no turn.
  SegmentSimilarity trusted_alignment(const std::vector<int>& trunk) const {
    std::vector<Vec> zs, xs;
    for (int k : trunk)
      if (in_.trusted_start[std::size_t(k)] && in_.start[std::size_t(k)] >= 0) {
        zs.push_back(in_.z[std::size_t(k)]);
        xs.push_back(q(in_.start[std::size_t(k)]));
      }
    SegmentSimilarity m;
    m.log_scale = std::log(in_.scale);
    if (zs.size() < 3) return m;
    Vec zc = Vec::Zero(), xc = Vec::Zero();
    for (std::size_t i = 0; i < zs.size(); ++i)
      zc += zs[i] / double(zs.size()), xc += xs[i] / double(xs.size());
    Mat H = Mat::Zero();
    double spread_z = 0.0, spread_x = 0.0;
    for (std::size_t i = 0; i < zs.size(); ++i) {
      H += (xs[i] - xc) * (zs[i] - zc).transpose();
      spread_z += (zs[i] - zc).squaredNorm();
      spread_x += (xs[i] - xc).squaredNorm();
    }
    m.rotation = *kabsch_rotation(H, 0.0);
    if (spread_z > 0.0 && spread_x > 0.0) m.log_scale = 0.5 * std::log(spread_x / spread_z);
    m.frame_centre = zc;
    m.template_centre = xc;
    return m;
  }

  // The trunk: the root segment and its children that have no joint with it (the chest on the
  // pelvis).
  bool in_trunk(std::size_t g) const {
    const int p = (*in_.segments)[g].parent;
    return p < 0 || ((*in_.segments)[std::size_t(p)].parent < 0 && parent_joints_[g].empty());
  }
  std::vector<int> trunk_slots() const {
    std::vector<int> trunk;
    for (std::size_t g = 0; g < maps_.size(); ++g)
      if (in_trunk(g))
        for (int k : in_.members[g])
          if (std::find(trunk.begin(), trunk.end(), k) == trunk.end()) trunk.push_back(k);
    return trunk;
  }

  // Some markers as one segment, fitted alone by this same solver from `from`.
  SegmentSimilarity fit_alone(const SegmentSimilarity& from, const std::vector<int>& slots) const {
    if (slots.size() < 4) return from;
    const std::vector<SegmentDef> one{SegmentDef{"alone", {}, "", -1, std::nullopt}};
    BodyFitInput sub = in_;
    sub.segments = &one;
    sub.members = {slots};
    sub.joints.clear();
    Fitter f(sub, o_);
    f.nested_ = true;
    f.start_log_scale_ = start_log_scale_;
    f.offset_ = offset_;
    f.maps_[0] = from;
    for (int it = 0; it < o_.iterations; ++it)
      if (!f.step()) break;
    return *f.maps_[0];
  }

  void start_segment(std::size_t g, const SegmentSimilarity& whole) {
    const auto& slots = in_.members[g];
    const auto joints = joints_of(g);
    if (slots.size() + joints.size() < 2 || slots.empty()) return;
    const int parent = (*in_.segments)[g].parent;
    if (joints.empty()) {  // from the whole body's pose (or its parent's), fitted alone
      SegmentSimilarity m = whole;
      if (parent >= 0 && maps_[std::size_t(parent)]) m = *maps_[std::size_t(parent)];
      m = slide_onto_surface(m, slots);
      // Only a segment with many markers (the chest, which bends on the pelvis) is held firmly
      // enough to fit alone.
      maps_[g] = parent >= 0 && slots.size() >= 5 ? fit_alone(m, slots) : m;
      return;
    }
    // A child turns about its joint: the best of a grid of turns from its parent's rotation.
    const Vec pivot = *joint_mean(g, false);
    const SegmentSimilarity& pm = *maps_[std::size_t(parent)];
    SegmentSimilarity m = pm;
    m.frame_centre = pivot;
    m.template_centre = pm(pivot);
    if (const auto straighten = straightening(g, pivot)) {
      // Near the straightened turn, or no turn at all where that fits better (a limb about as
      // straight as the template's, whose bone ends are markers off the axis).
      SegmentSimilarity straight = m;
      straight.rotation = pm.rotation * *straighten;
      straight = best_turn(straight, slots, o_.straightened_turn_deg);
      const double turned = Eigen::AngleAxisd(straight.rotation * pm.rotation.transpose()).angle();
      // Judged by the skin alone: the pull to the paper's answers, which tells apart places that
      // fit alike, is furthest off in the deep bends this choice is for (a crouching shank of
      // the development half stayed unbent, scored 0.0086 against 0.0087, with 4 times the bent
      // turn's misfit to the skin).
      maps_[g] = skin_score(m, slots, 0.0) <= skin_score(straight, slots, turned) ? m : straight;
    } else {
      maps_[g] = worst_residual(m, slots) > o_.turn_search_above ? best_turn(m, slots) : m;
    }
    // The turn that takes the segment's held markers onto their starts about the joint, where
    // that scores better: in a deep bend the grid's best place on the skin can be a wrong one.
    if (const auto held = held_turn(m, slots)) {
      const auto angle = [&](const SegmentSimilarity& s) {
        return Eigen::AngleAxisd(s.rotation * pm.rotation.transpose()).angle();
      };
      if (turn_score(*held, slots, angle(*held)) < turn_score(*maps_[g], slots, angle(*maps_[g])))
        maps_[g] = *held;
    }
  }

  // `about` turned about its frame centre (the joint) so that the segment's markers with a
  // trusted start land on those starts: by Kabsch where they and the joint span a plane, else by
  // the swing that lines their mean up (its twist kept); nullopt without such markers.
  std::optional<SegmentSimilarity> held_turn(const SegmentSimilarity& about,
                                             const std::vector<int>& slots) const {
    Mat H = Mat::Zero();
    Vec a_sum = Vec::Zero(), b_sum = Vec::Zero();
    int n = 0;
    for (int k : slots)
      if (in_.trusted_start[std::size_t(k)] && in_.start[std::size_t(k)] >= 0) {
        const Vec a = q(in_.start[std::size_t(k)]) - about.template_centre;
        const Vec b = in_.z[std::size_t(k)] - about.frame_centre;
        H += a * b.transpose();
        a_sum += a, b_sum += b;
        ++n;
      }
    if (n == 0 || a_sum.norm() < 1e-6 || b_sum.norm() < 1e-6) return std::nullopt;
    SegmentSimilarity m = about;
    if (const auto R = n >= 2 ? kabsch_rotation(H, 0.05) : std::nullopt) {
      m.rotation = *R;
    } else {  // markers along the bone: swing it onto theirs, the twist kept from `about`
      m.rotation =
          Mat(Eigen::Quaterniond::FromTwoVectors(about.rotation * b_sum, a_sum)) * about.rotation;
    }
    return m;
  }

  // The mean frame point of segment g's joints with its parent or (`distal`) with its children.
  std::optional<Vec> joint_mean(std::size_t g, bool distal) const {
    Vec sum = Vec::Zero();
    int n = 0;
    for (const FitJoint& j : in_.joints)
      if ((distal ? j.parent : j.segment) == int(g)) sum += j.point, ++n;
    if (n == 0) return std::nullopt;
    return Vec(sum / n);
  }

  // For an inner segment of a limb, one with joints both to its parent and to a child (a shank,
  // a forearm): the frame turn that lines its bone (pivot to child joint) up with its parent's
  // (the parent's pivot to this one). A shank bent 100 degrees back at the knee is otherwise
  // left to the turn search, whose best score is often a wrong place on the skin.
  std::optional<Mat> straightening(std::size_t g, const Vec& pivot) const {
    const int parent = (*in_.segments)[g].parent;
    const auto distal = joint_mean(g, true), parent_pivot = joint_mean(std::size_t(parent), false);
    if (!distal || !parent_pivot) return std::nullopt;
    const Vec bone = *distal - pivot, parent_bone = pivot - *parent_pivot;
    if (bone.norm() < 1e-6 || parent_bone.norm() < 1e-6) return std::nullopt;
    return Mat(Eigen::Quaterniond::FromTwoVectors(bone, parent_bone));
  }

  // Moves a map by the mean gap between its markers and their nearest surface points.
  SegmentSimilarity slide_onto_surface(SegmentSimilarity m, const std::vector<int>& slots) const {
    for (int it = 0; it < 20; ++it) {
      Vec step = Vec::Zero();
      for (int k : slots) {
        const Vec x = m(in_.z[std::size_t(k)]);
        step += nearest_q(x) - x;
      }
      step /= double(slots.size());
      m.template_centre += step;
      if (step.norm() < 1e-6) break;
    }
    return m;
  }

  double worst_residual(const SegmentSimilarity& m, const std::vector<int>& slots) const {
    double worst = 0.0;
    for (int k : slots) {
      const Vec x = m(in_.z[std::size_t(k)]);
      worst = std::max(worst, (nearest_q(x) - x).norm());
    }
    return worst;
  }

  // A turn's score: its skin score plus a pull towards the paper's answers (so that of the places
  // along a limb that fit alike the nearest wins).
  double turn_score(const SegmentSimilarity& m, const std::vector<int>& slots, double angle) const {
    const double cap = 9.0 * o_.robust_scale * o_.robust_scale;
    double s = skin_score(m, slots, angle);
    for (int k : slots)
      if (in_.start[std::size_t(k)] >= 0)
        s += std::min(std::pow(o_.start_pull, 2) *
                          (m(in_.z[std::size_t(k)]) - q(in_.start[std::size_t(k)])).squaredNorm(),
                      cap);
    return s;
  }
  // The markers' squared distances to the surface (capped) and a price on the turn (so that a
  // limb the markers do not turn stays as the template has it).
  double skin_score(const SegmentSimilarity& m, const std::vector<int>& slots, double angle) const {
    const double cap = 9.0 * o_.robust_scale * o_.robust_scale;
    double s = std::pow(o_.turn_price * angle, 2);
    for (int k : slots) {
      const Vec x = m(in_.z[std::size_t(k)]);
      s += std::min((nearest_q(x) - x).squaredNorm(), cap);
    }
    return s;
  }

  // The best of `from` and the grid of turns from it below max_deg (fit/turn_grid.hpp).
  SegmentSimilarity best_turn(const SegmentSimilarity& from, const std::vector<int>& slots,
                              int max_deg = 180) const {
    SegmentSimilarity best = from;
    double best_score = turn_score(from, slots, 0.0);
    for_each_grid_turn(max_deg, [&](const Vec& axis, double angle) {
      SegmentSimilarity m = from;
      m.rotation = Mat(Eigen::AngleAxisd(angle, axis)) * from.rotation;
      const double s = turn_score(m, slots, angle);
      if (s < best_score) best_score = s, best = m;
    });
    return best;
  }

  // Unknowns: per active segment (turn w, shift d, log-scale, log-stretch), then the offset.
  static constexpr int kUnknowns = 8;
  struct Layout {
    std::vector<int> entry;  // per segment: first unknown, or -1
    Eigen::Index size = 0;
  };
  Layout layout() const {
    Layout l;
    l.entry.assign(maps_.size(), -1);
    for (std::size_t g = 0; g < maps_.size(); ++g)
      if (maps_[g]) l.entry[g] = int(l.size), l.size += kUnknowns;
    ++l.size;  // the offset
    return l;
  }

  // d x / d unknowns of the segment's map at z: [-L [r]x, I, u, e^t (a.v) a] with r = R (z - c),
  // L the linear part, u = L r = x - template centre, v = e^log_scale r, t the log-stretch.
  using PointJacobian = Eigen::Matrix<double, 3, kUnknowns>;
  PointJacobian point_jacobian(const SegmentSimilarity& m, const Vec& z) const {
    const Vec r = m.rotation * (z - m.frame_centre), v = std::exp(m.log_scale) * r;
    const Mat L = m.linear();
    PointJacobian J;
    J.block<3, 3>(0, 0) = -L * skew(r);
    J.block<3, 3>(0, 3) = Mat::Identity();
    J.col(6) = L * r;
    J.col(7) = std::exp(m.log_stretch) * m.axis.dot(v) * m.axis;
    return J;
  }

  // The Gauss-Newton normal equations H delta = -g, summed term by term.
  struct Normal {
    Eigen::MatrixXd H;
    Eigen::VectorXd g;
    explicit Normal(Eigen::Index n) : H(Eigen::MatrixXd::Zero(n, n)), g(Eigen::VectorXd::Zero(n)) {}
    // Residual r with Jacobian J (columns for the unknowns `cols`), weight w.
    void add(const Eigen::MatrixXd& J, const std::vector<Eigen::Index>& cols,
             const Eigen::VectorXd& r, double w) {
      for (std::size_t a = 0; a < cols.size(); ++a) {
        g(cols[a]) += w * J.col(Eigen::Index(a)).dot(r);
        for (std::size_t b = 0; b < cols.size(); ++b)
          H(cols[a], cols[b]) += w * J.col(Eigen::Index(a)).dot(J.col(Eigen::Index(b)));
      }
    }
  };
  static std::vector<Eigen::Index> columns(const Layout& l, std::size_t seg) {
    std::vector<Eigen::Index> c;
    for (int i = 0; i < kUnknowns; ++i) c.push_back(l.entry[seg] + i);
    return c;
  }

  // A segment's markers: point to plane onto the offset skin (robustly weighted), a small
  // point-to-point share (which keeps a flat patch from drifting), and for the prior markers a
  // pull towards their answers (which holds the body from sliding along the skin as a whole).
  void add_markers(Normal& eq, const Layout& l, std::size_t seg) const {
    const SegmentSimilarity& m = *maps_[seg];
    std::vector<Eigen::Index> cols = columns(l, seg);
    cols.push_back(l.size - 1);  // the offset
    for (int k : in_.members[seg]) {
      const Vec z = in_.z[std::size_t(k)], x = m(z);
      const int row = nearest(x);
      const Vec n = N().row(row).transpose(), target = q(row);
      const PointJacobian Jp = point_jacobian(m, z);
      const double r = n.dot(x - target);
      const double w = 1.0 / (1.0 + std::pow(r / o_.robust_scale, 2));
      Eigen::MatrixXd J(1, kUnknowns + 1);
      J.leftCols(kUnknowns) = n.transpose() * Jp;
      J(0, kUnknowns) = -1.0;
      eq.add(J, cols, Eigen::VectorXd::Constant(1, r), w);
      Eigen::MatrixXd J3(3, kUnknowns + 1);
      J3.leftCols(kUnknowns) = Jp;
      J3.col(kUnknowns) = -n;
      eq.add(J3, cols, x - target, w * o_.point_share);
      if (in_.trusted_start[std::size_t(k)] && in_.start[std::size_t(k)] >= 0) {
        const Vec a = q(in_.start[std::size_t(k)]);
        const double wa = 1.0 / (1.0 + ((x - a).squaredNorm() / std::pow(2 * o_.robust_scale, 2)));
        eq.add(J3, cols, x - a, wa * o_.prior_pull * o_.prior_pull);
      }
    }
  }

  // A segment against its parent: its joints, the pose prior on its turn and the proportions
  // prior on its scale; a root's scale stays near the start's (from the priors).
  void add_segment_priors(Normal& eq, const Layout& l, std::size_t seg) const {
    const SegmentSimilarity& m = *maps_[seg];
    if (!m.axis.isZero()) {  // a limb's stretch stays near none
      Eigen::MatrixXd J = Eigen::MatrixXd::Zero(1, kUnknowns);
      J(0, 7) = o_.stretch_weight;
      eq.add(J, columns(l, seg), Eigen::VectorXd::Constant(1, o_.stretch_weight * m.log_stretch),
             1.0);
    }
    const int parent = (*in_.segments)[seg].parent;
    if (parent < 0 || !maps_[std::size_t(parent)]) {
      Eigen::MatrixXd J = Eigen::MatrixXd::Zero(1, kUnknowns);
      J(0, 6) = o_.root_scale_weight;
      eq.add(J, columns(l, seg),
             Eigen::VectorXd::Constant(1, o_.root_scale_weight * (m.log_scale - start_log_scale_)),
             1.0);
      return;
    }
    const SegmentSimilarity& pm = *maps_[std::size_t(parent)];
    std::vector<Eigen::Index> both = columns(l, seg);
    for (Eigen::Index c : columns(l, std::size_t(parent))) both.push_back(c);
    for (const FitJoint* j : joints_of(seg)) {
      Eigen::MatrixXd J(3, 2 * kUnknowns);
      J.leftCols(kUnknowns) = point_jacobian(m, j->point);
      J.rightCols(kUnknowns) = -point_jacobian(pm, j->point);
      eq.add(J, both, m(j->point) - pm(j->point), o_.joint_weight * j->weight);
    }
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(4, 2 * kUnknowns);
    J.block<3, 3>(0, 0) = o_.pose_weight * Mat::Identity();
    // A limb (or the head) off the trunk is turned towards the trunk, not the trunk towards it:
    // the trunk's many markers hold it, and a deep hip bend was otherwise split into a pelvis
    // tilted with the thighs and a chest bent back (the development half's crouches: thighs at
    // 35-48 degrees where the start had them at 90). A limb's inner segments keep the two-sided
    // prior: an upper arm's two markers leave its twist to its forearm's.
    if (!(in_trunk(std::size_t(parent)) && !in_trunk(seg)))
      J.block<3, 3>(0, kUnknowns) = -o_.pose_weight * Mat::Identity();
    J(3, 6) = o_.scale_weight;
    J(3, kUnknowns + 6) = -o_.scale_weight;
    Eigen::VectorXd r(4);
    r.head<3>() = o_.pose_weight * log_rotation(m.rotation * pm.rotation.transpose());
    r(3) = o_.scale_weight * (m.log_scale - pm.log_scale);
    // Cauchy in the bend: a knee bent 100 degrees is not pulled straight at the cost of its
    // markers (which the robust surface weight would let go), nor the pelvis turned towards it.
    const double bend = r.head<3>().norm() / o_.pose_weight;
    const double w_bend = std::sqrt(1.0 / (1.0 + std::pow(bend / o_.pose_bend_scale, 2)));
    J.topRows(3) *= w_bend;
    r.head<3>() *= w_bend;
    eq.add(J, both, r, 1.0);
  }

  // One Gauss-Newton step (correspondences renewed); false once it no longer moves.
  bool step() {
    const Layout l = layout();
    Normal eq(l.size);
    for (std::size_t seg = 0; seg < maps_.size(); ++seg)
      if (maps_[seg]) {
        add_markers(eq, l, seg);
        add_segment_priors(eq, l, seg);
      }
    const Eigen::Index off = l.size - 1;
    eq.H(off, off) += o_.offset_weight * o_.offset_weight;
    eq.g(off) += o_.offset_weight * o_.offset_weight * (offset_ - o_.marker_offset);
    eq.H.diagonal().array() += 1e-6;  // Levenberg: what nothing pins stays in place
    const Eigen::VectorXd delta = -eq.H.ldlt().solve(eq.g);
    if (!delta.allFinite()) return false;
    for (std::size_t seg = 0; seg < maps_.size(); ++seg) {
      if (!maps_[seg]) continue;
      SegmentSimilarity& m = *maps_[seg];
      const auto e = Eigen::Index(l.entry[seg]);
      // A trust region: a step turns at most 0.2 rad and scales by at most 3%.
      Vec w = delta.segment<3>(e);
      if (w.norm() > 0.2) w *= 0.2 / w.norm();
      m.rotation = exp_rotation(w) * m.rotation;
      m.template_centre += delta.segment<3>(e + 3);
      m.log_scale += std::clamp(delta(e + 6), -0.03, 0.03);
      m.log_stretch += std::clamp(delta(e + 7), -0.03, 0.03);
    }
    offset_ = std::clamp(offset_ + delta(off), 0.0, 0.05);
    return delta.lpNorm<Eigen::Infinity>() > 1e-7;
  }

  BodyFit finish(int iterations) const {
    BodyFit out;
    out.iterations = iterations;
    out.offset = offset_;
    const std::size_t n = in_.z.size();
    std::vector<Vec> sum(n, Vec::Zero());
    std::vector<int> count(n, 0);
    out.residual.assign(n, 0.0);
    out.joint_gap.assign(n, 0.0);
    for (std::size_t seg = 0; seg < maps_.size(); ++seg) {
      if (!maps_[seg]) continue;
      double gap = 0.0;
      for (const FitJoint* j : joints_of(seg))
        gap = std::max(
            gap, ((*maps_[seg])(j->point) - (*maps_[std::size_t(j->parent)])(j->point)).norm());
      for (int k : in_.members[seg]) {
        const Vec x = (*maps_[seg])(in_.z[std::size_t(k)]);
        const int row = nearest(x);
        const double r = std::abs(N().row(row).dot(x - q(row)));
        sum[std::size_t(k)] += x;
        ++count[std::size_t(k)];
        out.residual[std::size_t(k)] = std::max(out.residual[std::size_t(k)], r);
        out.joint_gap[std::size_t(k)] = std::max(out.joint_gap[std::size_t(k)], gap);
      }
    }
    out.y.resize(n);
    for (std::size_t k = 0; k < n; ++k)
      out.y[k] = count[k] ? Vec(sum[k] / count[k])
                          : Vec(in_.start[k] >= 0 ? q(in_.start[k]) : Vec::Zero());
    return out;
  }

  const BodyFitInput& in_;
  const BodyModelWeights& o_;
  std::vector<std::optional<SegmentSimilarity>> maps_;
  std::vector<std::vector<std::size_t>> parent_joints_;
  double offset_ = 0.0;
  bool nested_ = false;  // fitting the trunk alone
  double start_log_scale_ = 0.0;
};

}  // namespace

BodyFit fit_body(const BodyFitInput& in, const BodyModelWeights& options) {
  return Fitter(in, options).run();
}

}  // namespace registration::detail
