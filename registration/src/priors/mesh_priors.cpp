// Priors from the mesh (mesh_priors.hpp): the body's axes from cross-sections of its surface,
// then the evaluation's landmark rules (after CMU's marker guide) with the joints they need
// estimated from the same cross-sections (the crotch, the neck, the ankle) or from rings along
// the arms (the wrist, the elbow).

#include "registration/mesh_priors.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>

#include "limb_rings.hpp"
#include "pgm/error.hpp"

namespace registration {
namespace {

using Vec = Eigen::Vector3d;

// The connected pieces a set of points (two coordinates) falls into: the points binned into
// square cells, cells 8-connected. Returns each point's piece; pieces are numbered largest first.
std::vector<int> piece_of(const std::vector<Eigen::Vector2d>& points, double cell,
                          std::vector<int>* sizes = nullptr) {
  std::map<std::pair<long, long>, int> piece_of_cell;
  for (const auto& p : points)
    piece_of_cell[{long(std::floor(p.x() / cell)), long(std::floor(p.y() / cell))}] = -1;
  std::vector<int> count;
  for (auto& [start, label] : piece_of_cell) {
    if (label >= 0) continue;
    const int id = int(count.size());
    count.push_back(0);
    std::deque<std::pair<long, long>> queue{start};
    label = id;
    while (!queue.empty()) {
      const auto [i, j] = queue.front();
      queue.pop_front();
      for (long di = -1; di <= 1; ++di)
        for (long dj = -1; dj <= 1; ++dj)
          if (const auto it = piece_of_cell.find({i + di, j + dj});
              it != piece_of_cell.end() && it->second < 0) {
            it->second = id;
            queue.push_back(it->first);
          }
    }
  }
  std::vector<int> out;
  for (const auto& p : points) {
    const int id =
        piece_of_cell.at({long(std::floor(p.x() / cell)), long(std::floor(p.y() / cell))});
    ++count[std::size_t(id)];
    out.push_back(id);
  }
  // Renumber largest first.
  std::vector<int> order(count.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = int(k);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return count[std::size_t(a)] > count[std::size_t(b)]; });
  std::vector<int> rank(count.size());
  for (std::size_t k = 0; k < order.size(); ++k) rank[std::size_t(order[k])] = int(k);
  for (int& id : out) id = rank[std::size_t(id)];
  if (sizes) {
    sizes->clear();
    for (int id : order) sizes->push_back(count[std::size_t(id)]);
  }
  return out;
}

std::vector<int> pieces(const std::vector<Eigen::Vector2d>& points, double cell) {
  std::vector<int> sizes;
  piece_of(points, cell, &sizes);
  return sizes;
}

class Body {
 public:
  Body(const TriMesh& mesh, std::vector<int> candidates)
      : V_(mesh.V), vertices_(std::move(candidates)) {
    if (vertices_.empty())
      for (Eigen::Index v = 0; v < mesh.num_vertices(); ++v) vertices_.push_back(int(v));
    std::vector<char> is_candidate(std::size_t(mesh.num_vertices()), 0);
    for (int v : vertices_) is_candidate[std::size_t(v)] = 1;
    for (Eigen::Index k = 0; k < mesh.num_faces(); ++k) {
      if (mesh.F.row(k).minCoeff() < 0 || mesh.F.row(k).maxCoeff() >= mesh.num_vertices())
        throw pgm::Error("mesh priors: face " + std::to_string(k) +
                         " names a vertex the mesh lacks");
      if (is_candidate[std::size_t(mesh.F(k, 0))] && is_candidate[std::size_t(mesh.F(k, 1))] &&
          is_candidate[std::size_t(mesh.F(k, 2))])
        faces_.push_back(mesh.F.row(k));
    }
    lo_ = hi_ = V_.row(vertices_.front()).transpose();
    for (int v : vertices_) {
      lo_ = lo_.cwiseMin(V_.row(v).transpose());
      hi_ = hi_.cwiseMax(V_.row(v).transpose());
    }
  }

  const std::vector<int>& vertices() const { return vertices_; }
  const Eigen::MatrixX3d& V() const { return V_; }
  const std::vector<Eigen::Vector3i>& faces() const { return faces_; }
  // The median length of the body's edges (each face's first edge).
  double median_edge() const {
    std::vector<double> e;
    for (const Eigen::Vector3i& f : faces_) e.push_back((V_.row(f(0)) - V_.row(f(1))).norm());
    if (e.empty()) return 0.0;
    std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
    return e[e.size() / 2];
  }
  Vec at(int v) const { return V_.row(v).transpose(); }
  Vec extent() const { return hi_ - lo_; }

  // The pieces of the slice between fractions lo and hi of `up` from the end it points away
  // from, in the two other coordinates (cells of 2% of the longest extent).
  std::vector<int> slice_pieces(const SignedAxis& up, double lo, double hi) const {
    const int a = up.axis, b = (a + 1) % 3, c = (a + 2) % 3;
    const double length = extent()(a), cell = 0.02 * extent().maxCoeff();
    std::vector<Eigen::Vector2d> points;
    for (int v : vertices_) {
      const double t = (up.sign > 0 ? V_(v, a) - lo_(a) : hi_(a) - V_(v, a)) / length;
      if (t >= lo && t <= hi) points.emplace_back(V_(v, b), V_(v, c));
    }
    return pieces(points, cell);
  }

  // Two legs of like size at the bottom and one head at the top.
  bool stands_along(const SignedAxis& up) const {
    if (extent()(up.axis) < 0.6 * extent().maxCoeff()) return false;
    const std::vector<int> feet = slice_pieces(up, 0.03, 0.08);
    const std::vector<int> head = slice_pieces(up, 0.92, 0.97);
    if (feet.size() < 2 || head.empty()) return false;
    int feet_total = 0, head_total = 0;
    for (int n : feet) feet_total += n;
    for (int n : head) head_total += n;
    const bool two_legs = feet[0] + feet[1] >= 0.9 * feet_total && feet[1] >= 0.5 * feet[0];
    const bool one_head = head[0] >= 0.8 * head_total;
    return two_legs && one_head;
  }

  // Height along `up` of a point, as a fraction from the soles.
  double level(const Vec& p, const SignedAxis& up) const {
    const int a = up.axis;
    return (up.sign > 0 ? p(a) - lo_(a) : hi_(a) - p(a)) / extent()(a);
  }

 private:
  const Eigen::MatrixX3d& V_;
  std::vector<int> vertices_;
  std::vector<Eigen::Vector3i> faces_;  // the faces among the candidates
  Vec lo_, hi_;
};

SignedAxis detect_up(const Body& body) {
  std::vector<SignedAxis> found;
  for (int axis = 0; axis < 3; ++axis)
    for (int sign : {1, -1})
      if (body.stands_along({axis, sign})) found.push_back({axis, sign});
  if (found.empty())
    throw pgm::Error(
        "mesh priors: not a standing humanoid: no axis has two legs at one end and one head at "
        "the other (give --up if the body stands, arms 0-60 degrees below horizontal)");
  if (found.size() > 1)
    throw pgm::Error("mesh priors: the up axis is ambiguous (" + found[0].name() + " or " +
                     found[1].name() + "): give --up");
  // Files put a standing body's up along Y or Z; one along X is a body lying down.
  if (found.front().axis == 0)
    throw pgm::Error("mesh priors: the body lies along " + found.front().name() +
                     " (a standing body has Y or Z up): give --up " + found.front().name() +
                     " if it stands that way");
  return found.front();
}

// Front: the feet point forward of the shins.
SignedAxis detect_front(const Body& body, const SignedAxis& up) {
  const int lateral_or_depth[2] = {(up.axis + 1) % 3, (up.axis + 2) % 3};
  // The depth axis is the body's thinnest (arms and shoulders make it wide sideways).
  const int depth = body.extent()(lateral_or_depth[0]) < body.extent()(lateral_or_depth[1])
                        ? lateral_or_depth[0]
                        : lateral_or_depth[1];
  double foot = 0.0, shin = 0.0;
  int n_foot = 0, n_shin = 0;
  for (int v : body.vertices()) {
    const Vec p = body.at(v);
    const double t = body.level(p, up);
    if (t <= 0.02) foot += p(depth), ++n_foot;
    if (t >= 0.10 && t <= 0.14) shin += p(depth), ++n_shin;
  }
  if (n_foot == 0 || n_shin == 0)
    throw pgm::Error("mesh priors: no feet and shins found to tell the front: give --front");
  const double forward = foot / n_foot - shin / n_shin;
  if (std::abs(forward) < 0.005 * body.extent()(up.axis))
    throw pgm::Error("mesh priors: the feet do not point to a front: give --front");
  return {depth, forward > 0 ? 1 : -1};
}

struct Frame {
  Vec up, front, left;
  double floor = 0.0, height = 0.0, mid = 0.0;  // mid: the body's lateral centre
  double level(const Vec& p) const { return (p.dot(up) - floor) / height; }
  double lateral(const Vec& p) const { return p.dot(left) - mid; }
};

// Levels and widths of the body read off horizontal slices (fractions of the height, lateral
// positions in metres from the mid-line).
struct Slices {
  const Body& body;
  const Frame& f;

  // The surface's cross-section at level t within `reach` of the mid-line, as points every
  // 0.5% of the height along it, with their pieces (faces cut by the plane; the vertices alone
  // are too sparse: base.obj's come in rings 1-2 cm apart).
  struct Slice {
    std::vector<Vec> points;  // (lateral, level, depth)
    std::vector<int> piece;
    std::vector<int> sizes;
  };
  Slice at(double t, double reach = 0.15) const {
    Slice s;
    s.points = points_at(t, reach);
    std::vector<Eigen::Vector2d> flat;
    for (const Vec& p : s.points) flat.emplace_back(p.x(), p.z());
    s.piece = piece_of(flat, 0.01 * f.height, &s.sizes);
    return s;
  }
  // The same points without their pieces.
  std::vector<Vec> points_at(double t, double reach) const {
    std::vector<Vec> points;
    const double plane = f.floor + t * f.height, step = 0.005 * f.height;
    for (const Eigen::Vector3i& face : body.faces()) {
      Vec cut[3];
      int n = 0;
      for (int e = 0; e < 3; ++e) {
        const Vec a = body.at(face(e)), b = body.at(face((e + 1) % 3));
        const double ha = a.dot(f.up) - plane, hb = b.dot(f.up) - plane;
        if ((ha < 0.0) != (hb < 0.0) && n < 2) cut[n++] = a + (b - a) * (ha / (ha - hb));
      }
      if (n < 2) continue;
      const int samples = 1 + int((cut[1] - cut[0]).norm() / step);
      for (int k = 0; k <= samples; ++k) {
        const Vec p = cut[0] + (cut[1] - cut[0]) * (double(k) / samples);
        if (const double x = f.lateral(p); std::abs(x) <= reach * f.height)
          points.emplace_back(x, t, p.dot(f.front));
      }
    }
    return points;
  }
  // The mean lateral position of a slice's piece.
  static double centre(const Slice& s, int piece) {
    double sum = 0.0;
    int n = 0;
    for (std::size_t k = 0; k < s.points.size(); ++k)
      if (s.piece[k] == piece) sum += s.points[k].x(), ++n;
    return n ? sum / n : 0.0;
  }
  // The lateral centre of the leg on one side (+1 left, -1 right) at level t.
  double leg(double t, int side) const {
    const Slice s = at(t);
    for (int piece = 0; piece < int(s.sizes.size()) && piece < 3; ++piece)
      if (centre(s, piece) * side > 0.0) return centre(s, piece);
    throw pgm::Error("mesh priors: no leg on the " + std::string(side > 0 ? "left" : "right") +
                     " side at " + std::to_string(int(100 * t)) + "% of the height");
  }
  // Lateral extent of the piece nearest the mid-line at level t.
  double width(double t) const {
    const Slice s = at(t, 0.2);
    if (s.points.empty()) return 0.0;
    std::size_t nearest = 0;
    for (std::size_t k = 0; k < s.points.size(); ++k)
      if (std::abs(s.points[k].x()) < std::abs(s.points[nearest].x())) nearest = k;
    double lo = INFINITY, hi = -INFINITY;
    for (std::size_t k = 0; k < s.points.size(); ++k)
      if (s.piece[k] == s.piece[nearest])
        lo = std::min(lo, s.points[k].x()), hi = std::max(hi, s.points[k].x());
    return hi - lo;
  }
  // The crotch: the lowest level between 35% and 60% of the height where the surface crosses
  // the mid-line (below it the legs' cross-sections lie apart), to 0.05% of the height.
  double crotch() const {
    const auto crossed = [&](double t) {
      for (const Vec& p : points_at(t, 0.15))
        if (std::abs(p.x()) < 0.002 * f.height) return true;
      return false;
    };
    double lo = 0.35, hi = 0.60;
    if (crossed(lo) || !crossed(hi))
      throw pgm::Error(
          "mesh priors: no crotch between 35% and 60% of the height: not a standing "
          "humanoid with two legs");
    while (hi - lo > 0.0005) {
      const double mid = 0.5 * (lo + hi);
      (crossed(mid) ? hi : lo) = mid;
    }
    return hi;
  }
  // The neck: the narrowest level between the shoulders and the head.
  double neck() const {
    double best = 0.0, narrowest = INFINITY;
    for (double t = 0.80; t <= 0.93; t += 0.005)
      if (const double w = width(t); w > 0.0 && w < narrowest) narrowest = w, best = t;
    return best;
  }
};

// The landmarks as the evaluation defines them on MakeHuman's base.obj (subjects/landmarks.cpp,
// after CMU's marker guide), with the joints that rule set takes from MakeHuman's rig estimated
// from the surface instead: the hip and knee levels from the crotch's, the neck and the
// clavicles from the neck's narrowest cross-section. The constants were read off base.obj and the
// subjects suite's development shapes (their rig against these features; the test half's shapes
// were looked at only to report).
class Landmarks {
 public:
  Landmarks(const Body& body, const Frame& f) : body_(body), f_(f), slices_{body, f} {
    // The arms' rings 1.2% of the height wide, or an edge where the mesh is coarser (base.obj
    // decimated to under half its vertices: its wrists' rings held too few vertices, its wrist
    // bar 56 mm off).
    ring_width_ = std::max(0.006 * f.height, body.median_edge());
    neck_ = slices_.neck();
    const double crotch = slices_.crotch();
    hip_ = crotch + kHipAboveCrotch;
    knee_ = kKneeCrotchShare * crotch;
  }

  std::map<std::string, int> find() const {
    const double H = f_.height;
    std::map<std::string, int> out;
    // Head band (landmarks.cpp): the front markers over the temples, 70 degrees round from the
    // front at 95% of the height, the back ones 130 degrees round and lower, at 91%.
    for (int s : {1, -1})
      for (int front : {1, -1}) {
        const double a = (front > 0 ? 70.0 : 130.0) * std::numbers::pi / 180.0;
        const double band = (front > 0 ? 0.95 : 0.91) * H;
        const Vec dir = std::sin(a) * s * f_.left + std::cos(a) * f_.front;
        out[std::string(s > 0 ? "L" : "R") + (front > 0 ? "FHD" : "BHD")] = best(
            [&](const Vec& p) {
              return y(p) < 0.85 * H ? -std::numeric_limits<double>::infinity()
                                     : p.dot(dir) - std::pow(y(p) - band, 2) / kOffLine;
            },
            "the head band");
      }
    const double clavicle = (neck_ - 0.067) * H, neck01 = (neck_ - 0.0245) * H;
    const int clav = at(0.0, clavicle + 0.01 * H, f_.front, "CLAV (jugular notch)");
    out["CLAV"] = clav;
    out["STRN"] = at(0.0, y(body_.at(clav)) - 0.09 * H, f_.front, "STRN (xiphoid process)");
    out["C7"] = at(0.0, neck01, -f_.front, "C7 (base of the neck at the back)");
    out["T10"] = at(0.0, 0.715 * H, -f_.front, "T10 (mid back)");
    out["RBAC"] = at(-0.055 * H, 0.775 * H, -f_.front, "RBAC (right scapula)");
    const double hip = hip_ * H, hip_x = 0.0628 * H;
    const double shoulder_level = (neck_ - 0.07) * H, shoulder_x = 0.1016 * H;
    const double knee = (knee_ + kKneeMarkerAbove) * H;
    for (int s : {1, -1}) {
      const std::string S = s > 0 ? "L" : "R";
      const Vec lateral = s * f_.left;
      out[S + "FWT"] = at(s * 1.2 * hip_x, hip + 0.054 * H, f_.front, S + "FWT (ASIS)");
      out[S + "BWT"] = at(s * 0.027 * H, hip + 0.06 * H, -f_.front, S + "BWT (PSIS)");
      // Acromion: the top of the shoulder, above the humeral head.
      const double x0 = s * shoulder_x - s * 0.01, z0 = depth_centre(shoulder_level, x0);
      out[S + "SHO"] = highest_near(x0, z0, S + "SHO (acromion)");

      // Lateral femoral epicondyle: outermost near the knee joint, on the leg's own side.
      const double leg_x = slices_.leg(knee / H, s);
      out[S + "KNE"] = best(
          [&](const Vec& p) {
            if ((x(p) - leg_x) * s < -0.08 * H || std::abs(x(p) - leg_x) > 0.08 * H)
              return -std::numeric_limits<double>::infinity();
            return p.dot(lateral) - std::pow(y(p) - knee, 2) / kOffLine;
          },
          S + "KNE (lateral knee)");
    }
    for (int s : {1, -1}) {
      arm(s, out);
      leg(s, out);
    }
    return out;
  }

 private:
  // The arm on side s (+1 left) as rings from where it leaves the trunk (limb_rings.hpp), above
  // 40% of the height (a rest pose's hands hang above it): the wrist where the hand starts to
  // widen, the elbow at a share of the way there, and each marker the vertex furthest along a
  // direction across the arm there.
  void arm(int s, std::map<std::string, int>& out) const {
    const double H = f_.height, w = ring_width_;
    const std::string S = s > 0 ? "L" : "R";
    std::vector<char> in_arm(std::size_t(body_.V().rows()), 0);
    std::vector<int> root;
    for (int v : body_.vertices()) {
      const Vec p = body_.at(v);
      if (s * x(p) > kArmCut * H && f_.level(p) > 0.40) {
        in_arm[std::size_t(v)] = 1;
        if (s * x(p) < (kArmCut + 0.01) * H) root.push_back(v);
      }
    }
    if (root.empty()) throw pgm::Error("mesh priors: no " + S + " arm beside the trunk");
    const detail::LimbRings rings(body_.V(), body_.faces(), in_arm, root);
    const double length = rings.length();
    // The wrist: past the forearm's narrowest ring, where the hand starts: the arm 20% wider
    // for 1% of the height on (the narrowest ring itself lies anywhere along a slim forearm).
    double wrist = 0.0, narrowest = INFINITY;
    const double step = 0.0025 * H;
    for (double d = 0.55 * length; d <= 0.85 * length; d += step)
      if (const double r = rings.radius(d, w); r > 0.0 && r < narrowest) narrowest = r, wrist = d;
    for (double d = wrist; d <= 0.9 * length; d += step)
      if (rings.radius(d, w) > 1.2 * narrowest && rings.radius(d + 2 * step, w) > 1.2 * narrowest &&
          rings.radius(d + 4 * step, w) > 1.2 * narrowest) {
        wrist = std::max(wrist, d - kWristBefore * H);
        break;
      }
    const double elbow = kElbowShare * wrist;
    // The upper arm's axis from the rings of its middle (near the root they take in the armpit,
    // near the elbow the forearm's flesh, which a rest pose's bent arm puts in front of the
    // joint), and the elbow on that axis.
    const Vec c_upper = rings.centre(0.4 * elbow, w);
    const Vec upper = (rings.centre(0.8 * elbow, w) - c_upper).normalized();
    const Vec c_elbow = c_upper + 0.6 * elbow * upper;
    // The forearm between its rings' centres at the elbow and at the wrist.
    const Vec c_fore = rings.centre(elbow, w), c_wrist = rings.centre(wrist, w);
    const Vec fore = (c_wrist - c_fore).normalized();
    const Vec c_root = c_elbow - (c_wrist - c_elbow).norm() * upper;  // as long as the forearm
    const Vec lateral = s * f_.left;
    // The arm's lateral side: the body's made square to the arm (as the landmark rules have
    // it), or where the arm points within 30 degrees of the body's lateral (a T-pose), which
    // leaves that undefined, the body's swung with the arm from hanging down (the top of the
    // arm; the same as the other in the frontal plane).
    const auto lateral_of = [&](const Vec& axis) {
      const Vec square = lateral - lateral.dot(axis) * axis;
      return square.norm() >= 0.5 ? square
                                  : Vec(Eigen::Quaterniond::FromTwoVectors(-f_.up, axis) * lateral);
    };
    const auto arm_vertex = [&](const Vec& centre, const Vec& u, const Vec& dir,
                                const std::string& what) {
      return on_section(centre, u, dir, in_arm, what);
    };
    out[S + "UPA"] = arm_vertex(c_root + (s > 0 ? 0.5 : 0.4) * (c_elbow - c_root), upper,
                                lateral_of(upper), S + "UPA (lateral upper arm)");
    out[S + "ELB"] = arm_vertex(c_elbow, upper, lateral_of(upper), S + "ELB (lateral epicondyle)");
    out[S + "FRM"] =
        arm_vertex(0.5 * (c_fore + c_wrist), fore, lateral_of(fore), S + "FRM (forearm)");
    // Thumb to little finger: the wrist's widest direction across the arm, thumb to the front.
    const std::vector<int> ring = rings.ring(wrist, w);
    Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();
    for (int v : ring) {
      Vec p = body_.at(v) - c_wrist;
      p -= p.dot(fore) * fore;
      spread += p * p.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(spread);
    Vec thumb = eig.eigenvectors().col(2);
    if (thumb.dot(f_.front) < 0.0) thumb = -thumb;
    out[S + "WRA"] = arm_vertex(c_wrist, fore, thumb, S + "WRA (radial styloid)");
    out[S + "WRB"] = arm_vertex(c_wrist, fore, -thumb, S + "WRB (ulnar styloid)");
    const double knuckles = wrist + kFinReach * H;
    const Vec hand = (rings.centre(knuckles, w) - c_wrist).normalized();
    Vec back = hand.cross(thumb).normalized();
    if (back.dot(lateral + f_.up) < 0.0) back = -back;
    out[S + "FIN"] =
        arm_vertex(rings.centre(knuckles, w), hand, back, S + "FIN (back of the hand)");
  }

  // The leg on side s from horizontal slices: the ankle at a share of the height, the foot's
  // front from its furthest point forward, the shin and thigh at shares of the joints' levels.
  void leg(int s, std::map<std::string, int>& out) const {
    const double H = f_.height;
    const std::string S = s > 0 ? "L" : "R";
    const Vec lateral = s * f_.left;
    const double ankle = kAnkleLevel * H, knee = knee_ * H, hip = hip_ * H;
    const double ankle_x = slices_.leg(kAnkleLevel + 0.03, s);
    const auto own_leg = [&](const Vec& p, double leg_x) {
      return (x(p) - leg_x) * s > -0.08 * H && std::abs(x(p) - leg_x) <= 0.08 * H;
    };
    // The leg is told from the other by its slice at `leg_level` (the crotch may be near `level`).
    const auto extreme_at = [&](double level, const Vec& dir, const std::string& what,
                                double leg_level = -1.0) {
      const double leg_x = slices_.leg((leg_level < 0.0 ? level : leg_level) / H, s);
      return best(
          [&](const Vec& p) {
            if (!own_leg(p, leg_x)) return -std::numeric_limits<double>::infinity();
            return p.dot(dir) - std::pow(y(p) - level, 2) / kOffLine;
          },
          what);
    };
    out[S + "ANK"] = extreme_at(ankle, lateral, S + "ANK (lateral malleolus)");
    // The shin on the shank's lateral side, a little to the front (landmarks.cpp); the right
    // thigh well above the left.
    const double shin_turn = 75.0 * std::numbers::pi / 180.0;
    const Vec shin_side = std::cos(shin_turn) * f_.front + std::sin(shin_turn) * lateral;
    out[S + "SHN"] =
        extreme_at(knee + (s > 0 ? 0.5 : 0.35) * (ankle - knee), shin_side, S + "SHN (shin)");
    // Both thighs are told apart at the left marker's level: the right one's is near the crotch.
    const double left_thigh = 0.6, thigh = s > 0 ? left_thigh : 0.325;
    out[S + "THI"] = extreme_at(hip + thigh * (knee - hip), lateral, S + "THI (lateral thigh)",
                                hip + left_thigh * (knee - hip));
    out[S + "HEE"] = best(
        [&](const Vec& p) {
          if (!own_leg(p, ankle_x)) return -std::numeric_limits<double>::infinity();
          return -p.dot(f_.front) -
                 (std::pow(x(p) - ankle_x, 2) + std::pow(y(p) - kHeelLevel * H, 2)) / kOffLine;
        },
        S + "HEE (back of the heel)");
    // The foot from its furthest points back (the heel's vertex) and forward (the toes): the
    // metatarsal heads at shares of its length behind the toes.
    double tip = -INFINITY;
    for (int v : body_.vertices())
      if (const Vec p = body_.at(v); y(p) < 0.03 * H && own_leg(p, ankle_x))
        tip = std::max(tip, p.dot(f_.front));
    const double foot = tip - body_.at(out[S + "HEE"]).dot(f_.front);
    const auto forefoot = [&](double behind_tip, const Vec& dir, double level, double to_x,
                              const std::string& what) {
      const double z0 = tip - behind_tip * foot;
      return best(
          [&](const Vec& p) {
            if (!own_leg(p, ankle_x) || y(p) > 0.06 * H)
              return -std::numeric_limits<double>::infinity();
            const double off = std::pow(p.dot(f_.front) - z0, 2) +
                               (level >= 0.0 ? std::pow(y(p) - level, 2) : 0.0) +
                               (std::isnan(to_x) ? 0.0 : std::pow(x(p) - to_x, 2));
            return p.dot(dir) - off / kOffLine;
          },
          what);
    };
    out[S + "TOE"] = forefoot(kToeShare, f_.up, -1.0, ankle_x, S + "TOE (top of the forefoot)");
    out[S + "MT5"] =
        forefoot(kMt5Share, lateral, 0.01 * H, std::nan(""), S + "MT5 (lateral forefoot)");
  }

  // Of the vertices `in` holds within 12 cm of a cross-section (centre, axis u): the furthest
  // along dir made perpendicular to u, less a price on its distance from the section.
  int on_section(const Vec& centre, const Vec& u, const Vec& dir, const std::vector<char>& in,
                 const std::string& what) const {
    const Vec across = (dir - dir.dot(u) * u).normalized();
    return best(
        [&](const Vec& p) -> double {
          return (p - centre).norm() < 0.12
                     ? p.dot(across) - std::pow((p - centre).dot(u), 2) / kOffLine
                     : -INFINITY;
        },
        what, &in);
  }

  // Shares of the height and of the arm, read off base.obj and the development shapes.
  static constexpr double kArmCut = 0.105;       // the arm's root: this far from the mid-line
  static constexpr double kElbowShare = 0.5;     // of the way from the root to the wrist
  static constexpr double kWristBefore = 0.003;  // the joint: this far before the hand widens
  static constexpr double kFinReach = 0.04;      // past the wrist: the metacarpal heads
  static constexpr double kAnkleLevel = 0.047;   // the malleoli
  static constexpr double kHeelLevel = 0.036;    // the heel marker, level with the toe's
  // The knee joint, a share of the crotch's level (0.58-0.61 on base.obj and the development
  // shapes, whose legs' length a share of the height misses by up to 4 cm), and the knee
  // marker's level above it.
  static constexpr double kKneeCrotchShare = 0.597;
  static constexpr double kKneeMarkerAbove = 0.0094;
  // The hip joints' level above the crotch. MakeHuman's rig has it 0.049-0.054 of the height
  // above on those bodies; 0.056 keeps base.obj's waist and thigh landmarks (0.050-0.054 put its
  // right thigh marker a vertex off, 31 mm). The buttocks' furthest point back, used before,
  // missed the rig's hip by up to 0.008.
  static constexpr double kHipAboveCrotch = 0.056;
  static constexpr double kToeShare = 0.27;  // of the foot's length behind the toes' tip
  static constexpr double kMt5Share = 0.33;

  // Off the line a landmark is sought along, d metres cost d^2 / kOffLine of extremity.
  static constexpr double kOffLine = 0.04;

  double y(const Vec& p) const { return p.dot(f_.up) - f_.floor; }  // metres above the soles
  double x(const Vec& p) const { return f_.lateral(p); }

  template <class Score>
  int best(Score score, const std::string& what, const std::vector<char>* in = nullptr) const {
    int out = -1;
    double top = -INFINITY;
    for (int v : body_.vertices())
      if (!in || (*in)[std::size_t(v)])
        if (const double s = score(body_.at(v)); s > top) top = s, out = v;
    if (out < 0) throw pgm::Error("mesh priors: no vertex for " + what);
    return out;
  }
  // Along `dir` from the line at lateral x0 and height y0: the furthest vertex, less a price on
  // its distance from the line.
  int at(double x0, double y0, const Vec& dir, const std::string& what) const {
    return best(
        [&](const Vec& p) {
          return p.dot(dir) - (std::pow(x(p) - x0, 2) + std::pow(y(p) - y0, 2)) / kOffLine;
        },
        what);
  }
  // The highest vertex within 1.2 cm laterally and 2 cm front to back of (x0, z0), the box
  // widened until it holds one (vertices are centimetres apart on the shoulders).
  int highest_near(double x0, double z0, const std::string& what) const {
    for (double widen : {1.0, 1.5, 2.0, 3.0, 4.0}) {
      const double wx = 0.012 * widen, wz = 0.02 * widen;
      int out = -1;
      double top = -std::numeric_limits<double>::infinity();
      for (int v : body_.vertices()) {
        const Vec p = body_.at(v);
        if (std::abs(x(p) - x0) < wx && std::abs(p.dot(f_.front) - z0) < wz && y(p) > top)
          top = y(p), out = v;
      }
      if (out >= 0) return out;
    }
    throw pgm::Error("mesh priors: no vertex for " + what);
  }
  // The middle of the body front to back at a height (metres above the soles), within 3% of
  // the height of the lateral position x0.
  double depth_centre(double height, double x0) const {
    const auto s = slices_.at(height / f_.height, 0.2);
    double lo = INFINITY, hi = -INFINITY;
    for (const Vec& p : s.points)
      if (std::abs(p.x() - x0) < 0.03 * f_.height)
        lo = std::min(lo, p.z()), hi = std::max(hi, p.z());
    return lo <= hi ? 0.5 * (lo + hi) : 0.0;
  }

  const Body& body_;
  const Frame& f_;
  Slices slices_;
  double neck_ = 0.0, hip_ = 0.0, knee_ = 0.0;  // levels, fractions of the height
  double ring_width_ = 0.0;                     // metres: the arms' rings' half width
};

}  // namespace

Eigen::Vector3d SignedAxis::vector() const {
  return double(sign) * Vec::Unit(axis);
}

std::string SignedAxis::name() const {
  return std::string(sign > 0 ? "+" : "-") + char('X' + axis);
}

SignedAxis signed_axis_from_string(const std::string& text) {
  std::string t = text;
  int sign = 1;
  if (!t.empty() && (t[0] == '+' || t[0] == '-')) sign = t[0] == '-' ? -1 : 1, t.erase(0, 1);
  if (t.size() != 1 || std::string("XYZxyz").find(t[0]) == std::string::npos)
    throw pgm::Error("an axis is +X, -X, +Y, -Y, +Z or -Z, not \"" + text + "\"");
  return {std::toupper(static_cast<unsigned char>(t[0])) - 'X', sign};
}

namespace {

PriorProposal propose_on_body(const TriMesh& mesh, const std::vector<int>& candidates,
                              const PriorProposalOptions& options) {
  for (int v : candidates)
    if (v < 0 || v >= mesh.num_vertices())
      throw pgm::Error("mesh priors: candidate vertex " + std::to_string(v) +
                       " is not in the mesh");
  if (mesh.num_vertices() == 0) throw pgm::Error("mesh priors: the mesh has no vertices");
  const Body body(mesh, candidates);
  PriorProposal out;
  out.up_detected = !options.up;
  out.front_detected = !options.front;
  out.up = options.up ? *options.up : detect_up(body);
  out.front = options.front ? *options.front : detect_front(body, out.up);
  if (out.front.axis == out.up.axis)
    throw pgm::Error("mesh priors: up (" + out.up.name() + ") and front (" + out.front.name() +
                     ") are the same axis");
  Frame f;
  f.up = out.up.vector();
  f.front = out.front.vector();
  f.left = f.up.cross(f.front);
  out.left = f.left;
  double top = -INFINITY;
  f.floor = INFINITY;
  for (int v : body.vertices()) {
    const double h = body.at(v).dot(f.up);
    f.floor = std::min(f.floor, h), top = std::max(top, h);
  }
  f.height = top - f.floor;
  out.height = f.height;
  // The rules' sections and search radii are in metres: a mesh read in the wrong length unit
  // (base.obj, in decimetres, read as metres: 16.7 m) is no person, whatever its shape.
  if (!(f.height >= 0.5 && f.height <= 3.0)) {
    std::ostringstream what;
    what.precision(3);
    what << "mesh priors: the mesh is " << f.height << " m tall along " << out.up.name()
         << ", and the proposals are for a standing person 0.5-3 m tall: check the mesh's "
            "length unit (--mesh-units)";
    throw pgm::Error(what.str());
  }
  // The mid-line: the lateral centre of the torso at the chest's height.
  double sum = 0.0;
  int n = 0;
  for (int v : body.vertices()) {
    const Vec p = body.at(v);
    if (std::abs((p.dot(f.up) - f.floor) / f.height - 0.72) < 0.02) sum += p.dot(f.left), ++n;
  }
  f.mid = n ? sum / n : 0.0;
  out.priors = Landmarks(body, f).find();

  // What no standing body does: the knees above the shoulders, left and right swapped.
  const auto pos = [&](const char* m) { return body.at(out.priors.at(m)); };
  const auto lateral = [&](const char* m) { return pos(m).dot(f.left) - f.mid; };
  if (!(lateral("LSHO") > 0.05 * f.height && lateral("RSHO") < -0.05 * f.height &&
        lateral("LKNE") > 0.0 && lateral("RKNE") < 0.0))
    throw pgm::Error(
        "mesh priors: the shoulders or knees are not on their sides: not a body "
        "facing " +
        out.front.name() + " with " + out.up.name() + " up");
  return out;
}

}  // namespace

PriorProposal propose_priors(const TriMesh& mesh, const std::vector<int>& candidates,
                             const PriorProposalOptions& options) {
  try {
    return propose_on_body(mesh, candidates, options);
  } catch (const pgm::Error& e) {
    // A mesh with more than the body in it (MakeHuman's base.obj carries helper geometry, the
    // tights and skirt among it, in groups of their own) is no body as a whole.
    if (mesh.group_names.size() < 2 ||
        (!candidates.empty() && candidates.size() < vertices_of_groups(mesh, {}).size()))
      throw;
    std::string names;
    for (std::size_t g = 0; g < mesh.group_names.size() && g < 4; ++g)
      names += (g ? ", " : "") + mesh.group_names[g];
    if (mesh.group_names.size() > 4) names += ", ...";
    throw pgm::Error(std::string(e.what()) + "; the mesh has " +
                     std::to_string(mesh.group_names.size()) + " face groups (" + names +
                     "): perhaps only the body's group is meant");
  }
}

const std::vector<std::string>& paper_prior_markers() {
  static const std::vector<std::string> names{"CLAV", "STRN", "C7",   "T10",  "LFWT", "RFWT",
                                              "LSHO", "RSHO", "LFHD", "LKNE", "RKNE"};
  return names;
}

std::map<std::string, int> step_priors(const PriorProposal& proposal) {
  std::map<std::string, int> out;
  for (const std::string& name : paper_prior_markers()) out[name] = proposal.priors.at(name);
  return out;
}

CompletedPriors complete_priors(const TriMesh& mesh, const std::vector<int>& candidates,
                                const std::map<std::string, int>& given,
                                const std::vector<std::string>& known) {
  PriorProposal proposal;
  try {
    proposal = propose_priors(mesh, candidates);
  } catch (const pgm::Error& e) {
    return {{}, std::string("priors from the mesh: none (") + e.what() + ")"};
  }
  return complete_priors_from(mesh, proposal, given, known);
}

CompletedPriors complete_priors_from(const TriMesh& mesh, const PriorProposal& proposal,
                                     const std::map<std::string, int>& given,
                                     const std::vector<std::string>& known) {
  std::vector<double> gaps;
  for (const auto& [name, v] : given)
    if (const auto it = proposal.priors.find(name);
        it != proposal.priors.end() && v >= 0 && v < mesh.num_vertices())
      gaps.push_back((mesh.V.row(v) - mesh.V.row(it->second)).norm());
  std::sort(gaps.begin(), gaps.end());
  const double median_gap = gaps.empty() ? 0.0 : gaps[gaps.size() / 2];
  const std::string gap_mm = std::to_string(int(std::round(1000.0 * median_gap))) + " mm";
  if (median_gap > 0.05 * proposal.height)
    return {{},
            "priors from the mesh: none (they lie a median " + gap_mm +
                " from the given ones: another orientation or another body?)"};
  CompletedPriors out;
  for (const auto& [name, v] : proposal.priors)
    if (!given.count(name) && std::find(known.begin(), known.end(), name) != known.end())
      out.added[name] = v;
  out.note = "priors from the mesh: " + std::to_string(out.added.size()) + " markers (" +
             (gaps.empty() ? "none given to check them against"
                           : "median " + gap_mm + " from the given ones") +
             ")";
  return out;
}

}  // namespace registration
