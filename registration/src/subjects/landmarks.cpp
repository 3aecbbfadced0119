// The CMU 41 markers' landmark vertices on MakeHuman's base.obj (Y up, +Z front, the subject's
// left at +X), after CMU's marker guide: each rule picks the body vertex furthest along a
// direction within a small region set by MakeHuman's joints (bone heads) or by the body height.
// Where the guide is vague (head band, waist width, thigh and shin, sternum and T10 levels), the
// rules follow the shared CMU trials: the distances between their markers in frame 0 (checked in
// subjects_test.cpp), never what a registration answered.

#include <cmath>
#include <numbers>

#include "pgm/error.hpp"
#include "registration/subjects.hpp"

namespace registration {
namespace {

using Vec = Eigen::Vector3d;

// Off the line a landmark is sought along, d metres cost d^2 / kOffLine of extremity: 2 cm off
// costs 1 cm.
constexpr double kOffLine = 0.04;

class LandmarkFinder {
 public:
  LandmarkFinder(const Eigen::MatrixX3d& V, const std::vector<int>& body, const MakeHumanRig& rig)
      : V_(V), body_(body), rig_(rig) {
    double top = -INFINITY;
    floor_ = INFINITY;
    for (int v : body) top = std::max(top, V(v, 1)), floor_ = std::min(floor_, V(v, 1));
    height_ = top - floor_;
  }
  double height() const { return height_; }
  double level(double fraction) const { return floor_ + fraction * height_; }
  Vec head(const std::string& bone) const {
    const int b = rig_.find(bone);
    if (b < 0) throw pgm::Error("landmarks: the rig has no bone " + bone);
    return rig_.head(V_, b);
  }
  Vec tail(const std::string& bone) const {
    const int b = rig_.find(bone);
    if (b < 0) throw pgm::Error("landmarks: the rig has no bone " + bone);
    Vec sum = Vec::Zero();
    for (int v : rig_.bones[std::size_t(b)].tail) sum += V_.row(v).transpose();
    return sum / double(rig_.bones[std::size_t(b)].tail.size());
  }
  // The vertex furthest along `dir` among those `inside(p, widen)` accepts, widening the region
  // (widen = 1, 1.5, 2, 3, 4) until it holds a vertex: base.obj's vertex spacing varies from
  // millimetres on the face to 2 cm on the back.
  template <class Inside>
  int extreme(const Vec& dir, Inside inside, const std::string& what) const {
    for (double widen : {1.0, 1.5, 2.0, 3.0, 4.0}) {
      int best = -1;
      double best_score = -INFINITY;
      for (int v : body_) {
        const Vec p = V_.row(v);
        if (!inside(p, widen)) continue;
        const double s = p.dot(dir);
        if (s > best_score) best_score = s, best = v;
      }
      if (best >= 0) return best;
    }
    throw pgm::Error("landmarks: no body vertex for " + what);
  }
  // On a limb from joint a to joint b, near the cross-section at fraction t (within `radius` of
  // the axis point): the vertex furthest along `dir` made perpendicular to the limb, less a
  // price on its distance from the cross-section (so that sparse vertices still give the side
  // asked for).
  int on_limb(const Vec& a, const Vec& b, double t, const Vec& dir, const std::string& what,
              double radius = 0.12) const {
    const Vec u = (b - a).normalized(), centre = a + t * (b - a);
    const Vec across = (dir - dir.dot(u) * u).normalized();
    return best(
        [&](const Vec& p) {
          const double along = (p - centre).dot(u);
          return (p - centre).norm() < radius ? p.dot(across) - along * along / kOffLine
                                              : -INFINITY;
        },
        what);
  }
  // Along `dir` from the line x = x0, y = y0 (dir horizontal): the furthest vertex, less a price
  // on its distance from the line.
  int at(double x0, double y0, const Vec& dir, const std::string& what) const {
    return best(
        [&](const Vec& p) {
          const double off = std::pow(p.x() - x0, 2) + std::pow(p.y() - y0, 2);
          return p.dot(dir) - off / kOffLine;
        },
        what);
  }
  template <class Score>
  int best(Score score, const std::string& what) const {
    int out = -1;
    double top = -INFINITY;
    for (int v : body_) {
      const double s = score(Vec(V_.row(v)));
      if (s > top) top = s, out = v;
    }
    if (out < 0) throw pgm::Error("landmarks: no body vertex for " + what);
    return out;
  }

 private:
  const Eigen::MatrixX3d& V_;
  const std::vector<int>& body_;
  const MakeHumanRig& rig_;
  double floor_ = 0.0, height_ = 0.0;
};

const Vec kUp(0, 1, 0), kFront(0, 0, 1), kBack(0, 0, -1);

void add_side(const LandmarkFinder& f, char side, std::vector<Landmark>& out) {
  const double s = side == 'L' ? 1.0 : -1.0;
  const std::string S(1, side), bone_side = side == 'L' ? ".L" : ".R";
  const Vec lateral(s, 0, 0);
  const auto joint = [&](const std::string& bone) { return f.head(bone + bone_side); };
  const auto add = [&](const std::string& name, int vertex, const std::string& anatomy) {
    out.push_back({S + name, vertex, anatomy});
  };
  const double H = f.height();
  const Vec hip = joint("upperleg01"), knee = joint("lowerleg01"), ankle = joint("foot");
  const Vec shoulder = joint("upperarm01"), elbow = joint("lowerarm01"), wrist = joint("wrist");
  const Vec thumb = f.tail("finger1-3" + bone_side), little = f.head("finger5-1" + bone_side);
  const Vec knuckle3 = f.head("finger3-1" + bone_side);

  // Head band, as the shared CMU trials' head markers lie (their median distances, fitted to 7 mm
  // rms): the front markers over the temples, 70 degrees round from the front at 95% of the
  // height, the back ones 130 degrees round and lower, at 91%, where the band sits on the occiput.
  const auto on_band = [&](double degrees, double fraction, const char* what) {
    const double a = degrees * std::numbers::pi / 180.0, band = f.level(fraction);
    const Vec dir(s * std::sin(a), 0.0, std::cos(a));
    return f.best(
        [&](const Vec& p) {
          return p.y() < f.level(0.85) ? -INFINITY
                                       : p.dot(dir) - std::pow(p.y() - band, 2) / kOffLine;
        },
        what);
  };
  add("FHD", on_band(70.0, 0.95, "FHD"), "front of the head band, over the temple");
  add("BHD", on_band(130.0, 0.91, "BHD"), "back of the head band, low on the back of the head");
  // Acromion: the top of the shoulder, above the humeral head.
  add("SHO",
      f.extreme(
          kUp,
          [&](const Vec& p, double w) {
            return std::abs(p.x() - (shoulder.x() - s * 0.01)) < w * 0.012 &&
                   std::abs(p.z() - shoulder.z()) < w * 0.02;
          },
          "SHO"),
      "acromio-clavicular joint, top of the shoulder");
  add("UPA", f.on_limb(shoulder, elbow, side == 'L' ? 0.5 : 0.4, lateral, "UPA"),
      "lateral upper arm, half-way (right: 40%) from shoulder to elbow");
  add("ELB", f.on_limb(shoulder, elbow, 1.0, lateral, "ELB"), "lateral epicondyle of the humerus");
  add("FRM", f.on_limb(elbow, wrist, 0.5, lateral, "FRM"), "lateral forearm, half-way");
  add("WRA", f.on_limb(elbow, wrist, 1.0, thumb - wrist, "WRA", 0.06),
      "radial styloid: thumb side of the wrist");
  add("WRB", f.on_limb(elbow, wrist, 1.0, little - wrist, "WRB", 0.06),
      "ulnar styloid: little-finger side of the wrist");
  // The back of the hand faces away from the thumb's side of the palm plane.
  const Vec hand_axis = (knuckle3 - wrist).normalized();
  Vec dorsal = hand_axis.cross(little - thumb).normalized();
  if (dorsal.x() * s < 0.0) dorsal = -dorsal;  // at rest the backs of the hands face outwards
  add("FIN", f.on_limb(wrist, knuckle3, 0.8, dorsal, "FIN", 0.05),
      "back of the hand near the 2nd-3rd metacarpal heads");
  // Pelvis: ASIS about 9 cm above the hip joint centre and 20% further out (the trials' front
  // waist markers are 26 cm apart), PSIS a little higher, near the midline.
  add("FWT", f.at(1.2 * hip.x(), hip.y() + 0.054 * H, kFront, "FWT"),
      "front waist over the anterior superior iliac spine");
  add("BWT", f.at(s * 0.027 * H, hip.y() + 0.06 * H, kBack, "BWT"),
      "back waist over the posterior superior iliac spine");
  // Thigh and shin as the shared CMU trials place them (their markers against the knee, ankle
  // and waist markers): the right thigh marker well above the left one, the shin markers on the
  // shank's lateral side, 15 degrees to the front (round the knee-ankle line from the foot's
  // forward direction the trials' sit at 90-135 degrees, 2-3 cm off it), not on the tibia.
  add("THI", f.on_limb(hip, knee, side == 'L' ? 0.6 : 0.325, lateral, "THI"),
      "lateral thigh, 60% (right: 33%) from hip to knee");
  add("KNE", f.on_limb(hip, knee, 1.0, lateral, "KNE"), "lateral femoral epicondyle");
  const double shin_turn = 75.0 * std::numbers::pi / 180.0;  // from the front to the side
  const Vec shin_side = std::cos(shin_turn) * kFront + std::sin(shin_turn) * lateral;
  add("SHN", f.on_limb(knee, ankle, side == 'L' ? 0.5 : 0.35, shin_side, "SHN"),
      "lateral side of the shank, half-way (right: 35%) from knee to ankle");
  add("ANK", f.on_limb(knee, ankle, 1.0, lateral, "ANK", 0.08), "lateral malleolus");
  const Vec toe2 = joint("toe2-1"), toe5 = joint("toe5-1");
  const double toe_level = f.level(0.035);
  add("HEE",
      f.extreme(
          kBack,
          [&](const Vec& p, double w) {
            return std::abs(p.x() - ankle.x()) < w * 0.02 &&
                   std::abs(p.y() - toe_level) < w * 0.006;
          },
          "HEE"),
      "back of the heel (calcaneus), at about the toe marker's height");
  add("TOE",
      f.extreme(
          kUp,
          [&](const Vec& p, double w) {
            return std::abs(p.x() - toe2.x()) < w * 0.01 &&
                   std::abs(p.z() - (toe2.z() - 0.01)) < w * 0.01;
          },
          "TOE"),
      "top of the forefoot over the 2nd metatarsal head");
  add("MT5",
      f.extreme(
          lateral,
          [&](const Vec& p, double w) {
            return std::abs(p.z() - (toe5.z() - 0.01)) < w * 0.01 &&
                   std::abs(p.y() - toe5.y()) < w * 0.012;
          },
          "MT5"),
      "lateral forefoot over the 5th metatarsal head");
}

}  // namespace

std::vector<Landmark> cmu41_landmarks(const Eigen::MatrixX3d& V, const std::vector<int>& body,
                                      const MakeHumanRig& rig) {
  const LandmarkFinder f(V, body, rig);
  const double H = f.height();
  std::vector<Landmark> out;
  const Vec clavicle = f.head("clavicle.L"), neck = f.head("neck01");
  const int clav = f.at(0.0, clavicle.y() + 0.01 * H, kFront, "CLAV");
  out.push_back({"CLAV", clav, "jugular notch, where the clavicles meet the sternum"});
  // The xiphoid and T10 at about one level, as in the trials (their distances to CLAV and C7).
  out.push_back({"STRN", f.at(0.0, V(clav, 1) - 0.09 * H, kFront, "STRN"),
                 "xiphoid process, the lower end of the sternum"});
  out.push_back({"C7", f.at(0.0, neck.y(), kBack, "C7"),
                 "spinous process of C7, the base of the neck at the back"});
  out.push_back(
      {"T10", f.at(0.0, f.level(0.715), kBack, "T10"), "spinous process of T10, mid back"});
  out.push_back({"RBAC", f.at(-0.055 * H, f.level(0.775), kBack, "RBAC"),
                 "on the right scapula (no left twin)"});
  add_side(f, 'L', out);
  add_side(f, 'R', out);
  return out;
}

}  // namespace registration
