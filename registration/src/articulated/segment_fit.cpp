#include "articulated/segment_fit.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "fit/procrustes.hpp"
#include "fit/turn_grid.hpp"
#include "registration/prior.hpp"

namespace registration::detail {
namespace {

// The fitter's pulls towards where a segment is now, chosen on the generated demo body's ground
// truth (`mocapreg demo`), against the markers' squared distances to the skin:
// - a segment placed anew (best_placement), per unit of its distance from where it is, so that
//   of the places along a limb that fit alike the nearest wins;
// - a segment turned about its joint (rotation_about), per unit of its markers' distances from
//   their current points, so that a forearm does not fold onto the chest.
constexpr double kPlacementPull = 0.3;
constexpr double kTurnPull = 0.3;

Eigen::Vector3d mean_of(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& p : points) sum += p;
  return sum / double(points.size());
}

Eigen::Matrix3Xd columns(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Matrix3Xd out(3, Eigen::Index(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) out.col(Eigen::Index(i)) = points[i];
  return out;
}

}  // namespace

std::optional<JointPoint> joint_point(const SegmentJoint& joint,
                                      const std::vector<const Eigen::Vector3d*>& position,
                                      double height) {
  const auto present = [&](int m) { return m < 0 || position[std::size_t(m)]; };
  if (!std::all_of(joint.markers.begin(), joint.markers.end(), present) || !present(joint.from) ||
      !present(joint.to))
    return std::nullopt;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < joint.markers.size(); ++i)
    point += *position[std::size_t(joint.markers[i])] * (joint.marker_weights.empty()
                                                             ? 1.0 / double(joint.markers.size())
                                                             : joint.marker_weights[i]);
  if (joint.from >= 0) {
    const Eigen::Vector3d along =
        *position[std::size_t(joint.to)] - *position[std::size_t(joint.from)];
    if (along.norm() > 0.0) point += joint.distance * height * along.normalized();
  }
  return JointPoint{point, joint.weight};
}

std::optional<JointPoint> stand_in_joint(const MarkerSet& set, std::size_t g,
                                         const std::vector<const Eigen::Vector3d*>& position,
                                         double height) {
  const SegmentDef& def = set.segments()[g];
  if (!def.joint || def.parent < 0) return std::nullopt;
  const auto& pm = set.segments()[std::size_t(def.parent)].markers;
  for (int m : def.markers)
    if (position[std::size_t(m)] && std::find(pm.begin(), pm.end(), m) != pm.end())
      return std::nullopt;
  return joint_point(*def.joint, position, height);
}

// The segments being fitted, their maps and the joints between them.
struct SegmentFitter::Active {
  std::vector<int> seg;          // segment indices
  std::vector<SegmentMap> maps;  // per entry of seg
  struct Joint {
    std::size_t child, parent;  // entries of seg
    Eigen::Vector3d point;      // in the frame: a shared marker, or the segment's joint point
    double weight;              // of its pull
  };
  std::vector<Joint> joints;
  std::optional<Eigen::Matrix3d> G;  // skeleton -> frame axes, when bones are given
};

SegmentFitter::SegmentFitter(const FitSurface& surface, std::vector<FitSegment> segments,
                             const std::vector<Eigen::Vector3d>& z, SegmentFitOptions options)
    : surface_(surface), segments_(std::move(segments)), z_(z), options_(options) {}

SegmentMap SegmentFitter::local_fit(SegmentMap map, const std::vector<int>& slots,
                                    double scale) const {
  for (int it = 0; it < 20; ++it) {
    Eigen::Vector3d step = Eigen::Vector3d::Zero();
    for (int k : slots) {
      const Eigen::Vector3d p = map(z_[std::size_t(k)], scale);
      step += surface_.points.row(surface_.nearest(p)).transpose() - p;
    }
    step /= double(slots.size());
    map.template_centre += step;
    if (step.squaredNorm() < 1e-12 * map.template_centre.squaredNorm() + 1e-18) break;
  }
  return map;
}

// Every surface point tried as the first marker's place, the others scored by their squared
// distance to the surface, plus a small pull towards where the segment is now, so that of the
// places along a limb that fit alike the nearest wins.
Eigen::Vector3d SegmentFitter::best_placement(const SegmentMap& map, const std::vector<int>& slots,
                                              double scale) const {
  const Eigen::Vector3d first = map(z_[std::size_t(slots[0])], scale);
  std::vector<Eigen::Vector3d> rel;
  for (std::size_t a = 1; a < slots.size(); ++a)
    rel.push_back(map(z_[std::size_t(slots[a])], scale) - first);
  double best = INFINITY;
  Eigen::Vector3d best_shift = Eigen::Vector3d::Zero();
  for (Eigen::Index v = 0; v < surface_.points.rows(); ++v) {
    const Eigen::Vector3d p = surface_.points.row(v).transpose();
    double score = std::pow(kPlacementPull * (p - first).norm(), 2);
    for (std::size_t a = 0; a < rel.size() && score < best; ++a)
      score += (surface_.points.row(surface_.nearest(p + rel[a])).transpose() - (p + rel[a]))
                   .squaredNorm();
    if (score < best) {
      best = score;
      best_shift = p - first;
    }
  }
  return map.template_centre + best_shift;
}

// From the markers alone, the rotation R (template -> frame) of a segment turned about its joint
// (at `pivot_t` on the template, `pivot_f` in the frame): the best of a grid of turns from the
// parent's rotation (grid_turn), then ICP about the joint from it.
std::optional<Eigen::Matrix3d> SegmentFitter::rotation_about(
    const Eigen::Vector3d& pivot_t, const Eigen::Vector3d& pivot_f, const std::vector<int>& slots,
    const std::vector<Eigen::Vector3d>& x, const Eigen::Matrix3d& parent, double scale) const {
  std::vector<Eigen::Vector3d> a, now;  // the markers about the joint, template lengths
  for (std::size_t i = 0; i < slots.size(); ++i) {
    const Eigen::Vector3d v = scale * (z_[std::size_t(slots[i])] - pivot_f);
    if (v.norm() > 0.25 * options_.accept) {
      a.push_back(v);
      now.push_back(x[i]);
    }
  }
  if (a.size() < 2) return std::nullopt;
  Eigen::Matrix3d best = grid_turn(a, now, pivot_t, parent);
  for (int it = 0; it < 10; ++it) {
    // R^T a ~ b (b the targets about the pivot): R b ~ a, Kabsch on sum a b^T.
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    for (const auto& v : a) {
      const Eigen::Vector3d p = pivot_t + best.transpose() * v;
      H += v * (surface_.points.row(surface_.nearest(p)).transpose() - pivot_t).transpose();
    }
    const Eigen::Matrix3d next = *kabsch_rotation(H, 0.0, KabschProduct::Transposed);
    if ((next - best).norm() < 1e-9) break;
    best = next;
  }
  return best;
}

// Of a grid of turns from the parent's rotation (60 axes, 15 to 165 degrees, and none), the one
// with the least score: the markers' squared distances to the surface, a pull towards their
// current points `now` and a small price on the turn. `a`: the markers about the joint.
Eigen::Matrix3d SegmentFitter::grid_turn(const std::vector<Eigen::Vector3d>& a,
                                         const std::vector<Eigen::Vector3d>& now,
                                         const Eigen::Vector3d& pivot_t,
                                         const Eigen::Matrix3d& parent) const {
  const double price = 0.5 * options_.accept * options_.accept;  // per radian squared
  const auto score = [&](const Eigen::Matrix3d& R, double angle) {
    double sum = price * angle * angle;
    for (std::size_t i = 0; i < a.size(); ++i) {
      const Eigen::Vector3d p = pivot_t + R.transpose() * a[i];
      sum += (surface_.points.row(surface_.nearest(p)).transpose() - p).squaredNorm() +
             kTurnPull * kTurnPull * (p - now[i]).squaredNorm();
    }
    return sum;
  };
  Eigen::Matrix3d best = parent;
  double best_score = score(parent, 0.0);
  for_each_grid_turn(180, [&](const Eigen::Vector3d& axis, double angle) {
    const Eigen::Matrix3d R = parent * Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    const double s = score(R, angle);
    if (s < best_score) best_score = s, best = R;
  });
  return best;
}

// Each segment's template points, centred and turned by its bone, against its frame points,
// centred, in one Kabsch fit: G R_b (x - mean x) ~ (z - mean z).
std::optional<Eigen::Matrix3d> SegmentFitter::fit_g(const std::vector<int>& segs,
                                                    const Points& x) const {
  std::vector<Eigen::Vector3d> a, b;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const FitSegment& seg = segments_[std::size_t(segs[i])];
    if (!seg.bone || x[i].size() < 2) continue;
    std::vector<Eigen::Vector3d> zs;
    for (int k : seg.members) zs.push_back(z_[std::size_t(k)]);
    const Eigen::Vector3d xc = mean_of(x[i]), zc = mean_of(zs);
    for (std::size_t j = 0; j < zs.size(); ++j) {
      a.push_back(*seg.bone * (x[i][j] - xc));
      b.push_back(zs[j] - zc);
    }
  }
  return fit_rotation(columns(a), columns(b));
}

// Where the parent's map puts the joint, less where the child's does.
Eigen::Vector3d SegmentFitter::gap(const Active& act, std::size_t joint, double scale) {
  const auto& j = act.joints[joint];
  return act.maps[j.parent](j.point, scale) - act.maps[j.child](j.point, scale);
}

// Each active segment's markers through its map.
void SegmentFitter::map_markers(const Active& act, double scale, Points& mapped) const {
  for (std::size_t i = 0; i < act.seg.size(); ++i) {
    mapped[i].clear();
    for (int k : segments_[std::size_t(act.seg[i])].members)
      mapped[i].push_back(act.maps[i](z_[std::size_t(k)], scale));
  }
}

// ICP of the translations (and G) of all active segments together; returns the misfit.
double SegmentFitter::joint_icp(Active& act, double scale) const {
  const std::size_t na = act.seg.size();
  Points mapped(na);
  std::vector<std::vector<int>> target(na);
  for (std::size_t i = 0; i < na; ++i)
    target[i].assign(segments_[std::size_t(act.seg[i])].members.size(), -1);
  map_markers(act, scale, mapped);
  for (int it = 0; it < 30; ++it) {
    bool moved = false;
    for (std::size_t i = 0; i < na; ++i)
      for (std::size_t a = 0; a < mapped[i].size(); ++a) {
        const int t = surface_.nearest(mapped[i][a]);
        moved = moved || t != target[i][a];
        target[i][a] = t;
      }
    if (!moved) break;
    if (act.G && refit_g(act, target)) map_markers(act, scale, mapped);
    shift_step(act, mapped, target, scale);
    map_markers(act, scale, mapped);
  }
  return misfit(act, mapped, scale);
}

// With a skeleton, G again from the targets: markers over the whole body pin it far better than
// the trunk's first answer. Each map keeps its frame centre's template point. False when G is
// not determined.
bool SegmentFitter::refit_g(Active& act, const std::vector<std::vector<int>>& target) const {
  const std::size_t na = act.seg.size();
  std::vector<std::vector<Eigen::Vector3d>> x(na);
  for (std::size_t i = 0; i < na; ++i)
    for (int t : target[i]) x[i].push_back(surface_.points.row(t).transpose());
  const auto G = fit_g(act.seg, x);
  if (!G) return false;
  act.G = G;
  for (std::size_t i = 0; i < na; ++i)
    if (const Eigen::Matrix3d* bone = segments_[std::size_t(act.seg[i])].bone)
      act.maps[i].rotation = *G * *bone;
  return true;
}

// One least-squares step in the shifts, 3 per segment: the markers' distances to the tangent
// planes at their targets, the joints' gaps, and small stabilisers (a share of the
// point-to-point distance keeps a flat patch from drifting, and lambda |shift|^2 keeps in place
// what nothing else pins).
void SegmentFitter::shift_step(Active& act, const Points& mapped,
                               const std::vector<std::vector<int>>& target, double scale) const {
  constexpr double point_share = 0.05, lambda = 0.01;
  const std::size_t na = act.seg.size();
  const auto dim = Eigen::Index(3 * na);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(dim, dim);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(dim);
  for (std::size_t i = 0; i < na; ++i) {
    const auto o = Eigen::Index(3 * i);
    A.block<3, 3>(o, o) += lambda * Eigen::Matrix3d::Identity();
    for (std::size_t a = 0; a < mapped[i].size(); ++a) {
      const Eigen::Vector3d n = surface_.normals.row(target[i][a]).transpose();
      const Eigen::Matrix3d H = n * n.transpose() + point_share * Eigen::Matrix3d::Identity();
      A.block<3, 3>(o, o) += H;
      rhs.segment<3>(o) += H * (surface_.points.row(target[i][a]).transpose() - mapped[i][a]);
    }
  }
  for (const auto& j : act.joints) {
    const auto c = Eigen::Index(3 * j.child), p = Eigen::Index(3 * j.parent);
    const double w = j.weight;
    const Eigen::Matrix3d W = w * Eigen::Matrix3d::Identity();
    A.block<3, 3>(c, c) += W;
    A.block<3, 3>(p, p) += W;
    A.block<3, 3>(c, p) -= W;
    A.block<3, 3>(p, c) -= W;
    const Eigen::Vector3d d = gap(act, std::size_t(&j - act.joints.data()), scale);
    rhs.segment<3>(c) += w * d;
    rhs.segment<3>(p) -= w * d;
  }
  const Eigen::VectorXd shift = A.ldlt().solve(rhs);
  for (std::size_t i = 0; i < na; ++i)
    act.maps[i].template_centre += shift.segment<3>(Eigen::Index(3 * i));
}

// The squared distances of the mapped markers to the tangent planes, each capped, plus the
// joints' weighted squared gaps.
double SegmentFitter::misfit(const Active& act, const Points& mapped, double scale) const {
  const double cap = 4.0 * options_.accept * options_.accept;
  double misfit = 0.0;
  for (std::size_t i = 0; i < act.seg.size(); ++i)
    for (const Eigen::Vector3d& p : mapped[i]) {
      const int t = surface_.nearest(p);
      const double d = surface_.normals.row(t).dot(p - surface_.points.row(t).transpose());
      misfit += std::min(d * d, cap);
    }
  for (std::size_t j = 0; j < act.joints.size(); ++j)
    misfit += act.joints[j].weight * gap(act, j, scale).squaredNorm();
  return misfit;
}

SegmentFitter::Fit SegmentFitter::fit(const std::vector<Eigen::Vector3d>& x, double scale,
                                      const std::vector<char>& use_for_rotation,
                                      bool search_scale) const {
  Active act = start_maps(x, use_for_rotation, scale);
  if (act.seg.empty()) return finish(act, scale);
  if (!search_scale) {
    joint_icp(act, scale);
    return finish(act, scale);
  }
  const double best_scale = this->search_scale(act, scale);
  return finish(act, best_scale);
}

// G from the current points of the segments `use_for_rotation` allows, when there are bones
// (fit_g finds none otherwise).
std::optional<Eigen::Matrix3d> SegmentFitter::initial_g(
    const std::vector<Eigen::Vector3d>& x, const std::vector<char>& use_for_rotation) const {
  std::vector<int> segs;
  std::vector<std::vector<Eigen::Vector3d>> xs;
  for (std::size_t g = 0; g < segments_.size(); ++g) {
    if (!use_for_rotation[g]) continue;
    segs.push_back(int(g));
    xs.emplace_back();
    for (int k : segments_[g].members) xs.back().push_back(x[std::size_t(k)]);
  }
  return fit_g(segs, xs);
}

// The segments to fit (those with two markers or more and a determined rotation), each with its
// first map and its joints with its parent.
SegmentFitter::Active SegmentFitter::start_maps(const std::vector<Eigen::Vector3d>& x,
                                                const std::vector<char>& use_for_rotation,
                                                double scale) const {
  Active act;
  act.G = initial_g(x, use_for_rotation);
  std::vector<int> entry_of(segments_.size(), -1);
  for (std::size_t g = 0; g < segments_.size(); ++g) {
    if (segments_[g].members.size() < 2) continue;
    const int parent = segments_[g].parent;
    const int pe = parent >= 0 ? entry_of[std::size_t(parent)] : -1;
    if (const auto map = start_map(g, pe, x, act, scale)) {
      entry_of[g] = int(act.seg.size());
      act.seg.push_back(int(g));
      act.maps.push_back(*map);
    }
  }
  return act;
}

// Segment g's first map; its joints with its parent (entry `pe` of `act`, or -1) are added to
// `act`. nullopt, with no joint added, when its rotation is not determined.
std::optional<SegmentMap> SegmentFitter::start_map(std::size_t g, int pe,
                                                   const std::vector<Eigen::Vector3d>& x,
                                                   Active& act, double scale) const {
  const FitSegment& seg = segments_[g];
  std::vector<Eigen::Vector3d> xs, zs;
  for (int k : seg.members) {
    xs.push_back(x[std::size_t(k)]);
    zs.push_back(z_[std::size_t(k)]);
  }
  const std::vector<Eigen::Vector3d> at_frame =
      pe >= 0 ? add_joints(g, std::size_t(pe), act) : std::vector<Eigen::Vector3d>{};
  const std::optional<Eigen::Matrix3d> rot = start_rotation(seg, pe, at_frame, xs, zs, act, scale);
  if (!rot) {
    act.joints.erase(std::remove_if(act.joints.begin(), act.joints.end(),
                                    [&](const auto& j) { return j.child == act.seg.size(); }),
                     act.joints.end());
    return std::nullopt;
  }
  SegmentMap map{*rot, mean_of(xs), mean_of(zs)};
  // Where to start: a child turns about its joint with its parent. With none, and the rotation
  // known, a local fit from where the segment is now, or, when that does not fit (the paper's
  // answer put it far off), the best place anywhere.
  if (!at_frame.empty()) {
    map.frame_centre = mean_of(at_frame);
    map.template_centre = act.maps[std::size_t(pe)](map.frame_centre, scale);
  } else if (seg.bone) {
    map = local_fit(map, seg.members, scale);
    if (surface_rms(surface_, map, z_, seg.members, scale) > options_.accept)
      map.template_centre = best_placement(map, seg.members, scale);
  }
  return map;
}

// Segment g's joints with its parent (entry `pe` of `act`), added to `act` as the next entry's:
// the markers they share, or else the segment's joint point. Returns the joints' frame points.
std::vector<Eigen::Vector3d> SegmentFitter::add_joints(std::size_t g, std::size_t pe,
                                                       Active& act) const {
  const FitSegment& seg = segments_[g];
  const auto& pm = segments_[std::size_t(seg.parent)].members;
  std::vector<Eigen::Vector3d> at_frame;
  for (int k : seg.members)
    if (std::find(pm.begin(), pm.end(), k) != pm.end()) {
      at_frame.push_back(z_[std::size_t(k)]);
      act.joints.push_back({act.seg.size(), pe, at_frame.back(), options_.joint_weight});
    }
  if (at_frame.empty() && seg.joint) {
    at_frame.push_back(seg.joint->point);
    act.joints.push_back(
        {act.seg.size(), pe, at_frame.back(), options_.joint_weight * seg.joint->weight});
  }
  return at_frame;
}

// A segment's first rotation: its bone's turned by G; without a bone, its turn about its joint
// (frame points `at_frame`) or, with no joint, Kabsch on its markers.
std::optional<Eigen::Matrix3d> SegmentFitter::start_rotation(
    const FitSegment& seg, int pe, const std::vector<Eigen::Vector3d>& at_frame,
    const std::vector<Eigen::Vector3d>& xs, const std::vector<Eigen::Vector3d>& zs,
    const Active& act, double scale) const {
  if (seg.bone) {
    if (act.G) return Eigen::Matrix3d(*act.G * *seg.bone);
    return std::nullopt;
  }
  if (!at_frame.empty()) {
    const Eigen::Vector3d pf = mean_of(at_frame);
    return rotation_about(act.maps[std::size_t(pe)](pf, scale), pf, seg.members, xs,
                          act.maps[std::size_t(pe)].rotation, scale);
  }
  return fit_rotation(columns(xs), columns(zs));
}

// Joint ICP at each scale within the range of `scale`: coarse steps of 1%, then quarter steps
// around the best. Leaves the best fit in `act` and returns its scale.
double SegmentFitter::search_scale(Active& act, double scale) const {
  double best_misfit = INFINITY, best_scale = scale;
  Active best = act;
  const auto try_scale = [&](double s) {
    Active trial = act;
    const double misfit = joint_icp(trial, s);
    if (misfit < best_misfit) {
      best_misfit = misfit;
      best_scale = s;
      best = std::move(trial);
    }
  };
  const int steps = int(std::round(options_.scale_range / 0.01));
  for (int i = -steps; i <= steps; ++i) try_scale(scale * (1.0 + 0.01 * i));
  const double centre = best_scale;
  for (int i = -3; i <= 3; ++i)
    if (i != 0) try_scale(centre * (1.0 + 0.0025 * i));
  act = std::move(best);
  return best_scale;
}

// The fitted segments' maps (where they fit), RMS distances and holds at `scale`.
SegmentFitter::Fit SegmentFitter::finish(const Active& act, double scale) const {
  const std::size_t n_seg = segments_.size();
  Fit out;
  out.maps.resize(n_seg);
  out.rms.assign(n_seg, INFINITY);
  out.hold.assign(n_seg, 0.0);
  out.scale = scale;
  std::vector<Eigen::Matrix3d> held(act.seg.size(), Eigen::Matrix3d::Zero());
  for (const auto& j : act.joints)
    for (std::size_t e : {j.child, j.parent}) held[e] += j.weight * Eigen::Matrix3d::Identity();
  for (std::size_t i = 0; i < act.seg.size(); ++i) {
    const auto g = std::size_t(act.seg[i]);
    const std::vector<int>& members = segments_[g].members;
    for (int k : members) {
      const Eigen::Vector3d p = act.maps[i](z_[std::size_t(k)], out.scale);
      const Eigen::Vector3d nv = surface_.normals.row(surface_.nearest(p)).transpose();
      held[i] += nv * nv.transpose();
    }
    out.hold[g] = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(held[i]).eigenvalues()(0) /
                  double(members.size());
    out.rms[g] = surface_rms(surface_, act.maps[i], z_, members, out.scale);
    if (out.rms[g] <= options_.accept) out.maps[g] = act.maps[i];
  }
  return out;
}

}  // namespace registration::detail
