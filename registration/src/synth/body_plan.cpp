#include "synth/body_plan.hpp"

#include <Eigen/Geometry>
#include <map>

namespace registration::synth::detail {
namespace {

using Eigen::Vector3d;

// Mirrors a point of the subject's left side (+X) to the right side.
Vector3d mirror(const Vector3d& p) {
  return {-p.x(), p.y(), p.z()};
}

// Canonical joint positions of the left side and the midline, metres, for a body about 1.75 m
// tall (proportions after Drillis and Contini's segment table).
struct Joints {
  Vector3d pelvis{0.0, 0.97, 0.0};
  Vector3d hip{0.09, 0.91, 0.0};
  Vector3d knee{0.095, 0.50, 0.005};
  Vector3d ankle{0.10, 0.085, -0.01};
  Vector3d ball{0.105, 0.025, 0.135};
  Vector3d toe_tip{0.11, 0.02, 0.195};
  Vector3d lumbar{0.0, 1.10, -0.01};
  Vector3d lower_chest{0.0, 1.22, -0.015};
  Vector3d neck_base{0.0, 1.43, -0.025};
  Vector3d mid_neck{0.0, 1.51, -0.015};
  Vector3d skull_base{0.0, 1.58, 0.0};
  Vector3d head_top{0.0, 1.70, 0.01};
  Vector3d shoulder{0.17, 1.40, -0.025};
  Vector3d elbow{0.455, 1.40, -0.025};
  Vector3d wrist{0.695, 1.40, -0.025};
  Vector3d carpus{0.715, 1.397, -0.022};
  Vector3d knuckles{0.785, 1.392, -0.02};
  Vector3d finger_tip{0.845, 1.388, -0.02};
  Vector3d thumb_tip{0.765, 1.39, 0.05};
};

struct BoneSpec {
  const char* name;
  const char* parent;  // "" for the root
  Vector3d end;
  std::vector<Dof> dofs;
  Eigen::Matrix3d axis;
  BodyPart part;
};

Eigen::Matrix3d about_z(double degrees) {
  return Eigen::AngleAxisd(degrees * EIGEN_PI / 180.0, Vector3d::UnitZ()).toRotationMatrix();
}

std::vector<BoneSpec> bone_specs(const Joints& j) {
  using D = Dof;
  using P = BodyPart;
  const std::vector<Dof> xyz{D::RX, D::RY, D::RZ};
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  std::vector<BoneSpec> s;
  s.push_back({"root", "", j.pelvis, {D::TX, D::TY, D::TZ, D::RX, D::RY, D::RZ}, I, P::Pelvis});
  for (int side = 0; side < 2; ++side) {
    const bool left = side == 0;
    auto m = [&](const Vector3d& p) { return left ? p : mirror(p); };
    const P thigh = left ? P::LeftThigh : P::RightThigh;
    const P shank = left ? P::LeftShank : P::RightShank;
    const P foot = left ? P::LeftFoot : P::RightFoot;
    constexpr const char* names[2][5] = {{"lhipjoint", "lfemur", "ltibia", "lfoot", "ltoes"},
                                         {"rhipjoint", "rfemur", "rtibia", "rfoot", "rtoes"}};
    s.push_back({names[side][0], "root", m(j.hip), {}, I, P::Pelvis});
    s.push_back({names[side][1], names[side][0], m(j.knee), xyz, I, thigh});
    s.push_back({names[side][2], names[side][1], m(j.ankle), {D::RX}, I, shank});
    s.push_back({names[side][3], names[side][2], m(j.ball), {D::RX, D::RZ}, I, foot});
    s.push_back({names[side][4], names[side][3], m(j.toe_tip), {D::RX}, I, foot});
  }
  s.push_back({"lowerback", "root", j.lumbar, xyz, I, P::Pelvis});
  s.push_back({"upperback", "lowerback", j.lower_chest, xyz, I, P::Torso});
  s.push_back({"thorax", "upperback", j.neck_base, xyz, I, P::Torso});
  s.push_back({"lowerneck", "thorax", j.mid_neck, xyz, I, P::Torso});
  s.push_back({"upperneck", "lowerneck", j.skull_base, xyz, I, P::Head});
  s.push_back({"head", "upperneck", j.head_top, xyz, I, P::Head});
  for (int side = 0; side < 2; ++side) {
    const bool left = side == 0;
    auto m = [&](const Vector3d& p) { return left ? p : mirror(p); };
    constexpr const char* names[2][7] = {
        {"lclavicle", "lhumerus", "lradius", "lwrist", "lhand", "lfingers", "lthumb"},
        {"rclavicle", "rhumerus", "rradius", "rwrist", "rhand", "rfingers", "rthumb"}};
    const P upper = left ? P::LeftUpperArm : P::RightUpperArm;
    const P fore = left ? P::LeftForearm : P::RightForearm;
    const P hand = left ? P::LeftHand : P::RightHand;
    s.push_back({names[side][0], "thorax", m(j.shoulder), {D::RY, D::RZ}, I, P::Torso});
    s.push_back({names[side][1], names[side][0], m(j.elbow), xyz, I, upper});
    // The elbow's one dof is flexion: in the T-pose (palms down) it turns the forearm forward
    // about the vertical, so the radius's local x is -Y on the left and +Y on the right.
    s.push_back(
        {names[side][2], names[side][1], m(j.wrist), {D::RX}, about_z(left ? -90 : 90), fore});
    s.push_back({names[side][3], names[side][2], m(j.carpus), {D::RY}, I, hand});
    s.push_back({names[side][4], names[side][3], m(j.knuckles), {D::RX, D::RZ}, I, hand});
    s.push_back({names[side][5], names[side][4], m(j.finger_tip), {D::RX}, I, hand});
    s.push_back({names[side][6], names[side][3], m(j.thumb_tip), {D::RX, D::RZ}, I, hand});
  }
  return s;
}

Primitive cone(Vector3d a, double ra, Vector3d b, double rb, double blend) {
  Primitive p;
  p.kind = Primitive::Kind::RoundCone;
  p.a = a;
  p.b = b;
  p.ra = ra;
  p.rb = rb;
  p.blend = blend;
  return p;
}

Primitive ellipsoid(Vector3d centre, Vector3d radii, double blend) {
  Primitive p;
  p.kind = Primitive::Kind::Ellipsoid;
  p.a = centre;
  p.b = radii;
  p.blend = blend;
  return p;
}

Primitive mirrored(Primitive p) {
  p.a = mirror(p.a);
  if (p.kind == Primitive::Kind::RoundCone) p.b = mirror(p.b);
  return p;
}

std::vector<Primitive> primitives(const Joints& j) {
  std::vector<Primitive> out;
  // Trunk and head, on the midline. The torso is wider (x) than deep (z).
  out.push_back(ellipsoid({0.0, 0.955, -0.01}, {0.165, 0.115, 0.11}, 0.0));           // pelvis
  out.push_back(ellipsoid({0.0, 1.10, 0.005}, {0.145, 0.15, 0.10}, 0.06));            // abdomen
  out.push_back(ellipsoid({0.0, 1.28, -0.005}, {0.165, 0.15, 0.115}, 0.06));          // chest
  out.push_back(cone({0.0, 1.38, -0.03}, 0.062, {0.0, 1.585, -0.005}, 0.052, 0.04));  // neck
  out.push_back(ellipsoid({0.0, 1.645, 0.012}, {0.079, 0.105, 0.097}, 0.03));         // skull
  out.push_back(ellipsoid({0.0, 1.585, 0.04}, {0.058, 0.05, 0.06}, 0.03));            // jaw
  out.push_back(ellipsoid({0.0, 1.635, 0.105}, {0.014, 0.024, 0.02}, 0.012));         // nose
  // Limbs of the left side; the right side mirrors them.
  std::vector<Primitive> left;
  left.push_back(cone({0.02, 1.41, -0.03}, 0.06, j.shoulder, 0.052, 0.05));       // trapezius
  left.push_back(ellipsoid({0.19, 1.395, -0.025}, {0.075, 0.058, 0.058}, 0.04));  // deltoid
  left.push_back(cone(j.shoulder, 0.048, j.elbow, 0.036, 0.03));                  // upper arm
  left.push_back(cone(j.elbow, 0.036, j.wrist, 0.026, 0.02));                     // forearm
  left.push_back(ellipsoid({0.52, 1.40, -0.025}, {0.075, 0.037, 0.04}, 0.02));    // forearm muscle
  left.push_back(ellipsoid({0.74, 1.394, -0.02}, {0.05, 0.018, 0.044}, 0.02));    // palm
  left.push_back(ellipsoid({0.805, 1.39, -0.02}, {0.042, 0.014, 0.04}, 0.02));    // fingers
  left.push_back(cone({0.715, 1.394, 0.005}, 0.0135, j.thumb_tip, 0.0115, 0.025));  // thumb
  left.push_back(ellipsoid({0.07, 0.90, -0.045}, {0.09, 0.10, 0.08}, 0.04));        // buttock
  left.push_back(cone(j.hip, 0.085, j.knee, 0.052, 0.04));                          // thigh
  left.push_back(cone(j.knee, 0.05, j.ankle, 0.032, 0.03));                         // shank
  left.push_back(ellipsoid({0.098, 0.36, -0.025}, {0.05, 0.11, 0.05}, 0.03));       // calf
  left.push_back(ellipsoid({0.10, 0.04, -0.035}, {0.036, 0.04, 0.042}, 0.03));      // heel
  left.push_back(ellipsoid({0.105, 0.03, 0.09}, {0.048, 0.032, 0.11}, 0.03));       // forefoot
  for (const auto& p : left) out.push_back(p);
  for (const auto& p : left) out.push_back(mirrored(p));
  return out;
}

struct SkinSpec {
  const char* bone;
  Vector3d a, b;
  double radius;
  bool mirrored_side;  // a left bone whose right twin is made by mirroring
};

std::vector<SkinSpec> skin_specs(const Joints& j) {
  // Segments are trimmed or extended from the bones where that keeps the weights of a landmark
  // with one segment: the top of the shoulder stays with the clavicle when the arm turns, the
  // heel with the foot.
  return {
      {"root", {-0.07, 0.94, -0.01}, {0.07, 0.94, -0.01}, 0.11, false},
      {"lowerback", {0.0, 0.99, -0.01}, j.lumbar, 0.13, false},
      {"upperback", j.lumbar, j.lower_chest, 0.13, false},
      {"thorax", j.lower_chest, {0.0, 1.40, -0.025}, 0.14, false},
      {"lowerneck", j.neck_base, j.mid_neck, 0.06, false},
      {"upperneck", j.mid_neck, j.skull_base, 0.055, false},
      {"head", {0.0, 1.60, 0.01}, {0.0, 1.69, 0.01}, 0.09, false},
      {"lclavicle", {0.03, 1.41, -0.025}, {0.19, 1.40, -0.025}, 0.065, true},
      {"lhumerus", {0.21, 1.40, -0.025}, j.elbow, 0.045, true},
      {"lradius", j.elbow, j.wrist, 0.032, true},
      {"lwrist", j.wrist, j.carpus, 0.028, true},
      {"lhand", j.carpus, j.knuckles, 0.035, true},
      {"lfingers", {0.79, 1.39, -0.02}, {0.84, 1.388, -0.02}, 0.03, true},
      {"lthumb", {0.715, 1.394, 0.005}, j.thumb_tip, 0.013, true},
      {"lfemur", j.hip, j.knee, 0.07, true},
      {"ltibia", j.knee, j.ankle, 0.045, true},
      {"lfoot", {0.10, 0.04, -0.05}, j.ball, 0.045, true},
      {"ltoes", j.ball, j.toe_tip, 0.03, true},
  };
}

// The canonical body's height, soles to the top of the head (make_body scales it to the
// options' height).
constexpr double kHeight = 1.75;

std::vector<Landmark> landmarks(const Joints& j) {
  const Vector3d head_centre{0.0, 1.655, 0.012};
  auto along = [](const Vector3d& a, const Vector3d& b, double t) { return a + t * (b - a); };
  // Left-side landmarks; mirrored for the right except where CMU is deliberately asymmetric.
  struct Side {
    std::string name;
    Vector3d anchor, direction;
  };
  std::vector<Side> left{
      // The head band as CMU's subjects wear it: over the temples, low on the back of the head.
      {"FHD", head_centre, {0.94, 0.15, 0.34}},
      {"BHD", head_centre, {0.72, -0.45, -0.6}},
      {"SHO", j.shoulder, {0.1, 1.0, 0.0}},
      {"ELB", j.elbow, {0.0, 1.0, 0.0}},  // lateral epicondyle: on the flexion axis
      {"FRM", along(j.elbow, j.wrist, 0.5), {0.0, 1.0, 0.0}},
      {"WRA", j.wrist, {0.0, 0.3, 1.0}},   // thumb side (palms down, thumbs forward)
      {"WRB", j.wrist, {0.0, 0.3, -1.0}},  // little-finger side
      {"FIN", {0.765, 1.392, -0.005}, {0.0, 1.0, 0.0}},
      {"FWT", {0.11, 0.99, 0.0}, {0.3, 0.0, 1.0}},
      {"BWT", {0.06, 1.00, 0.0}, {0.2, 0.0, -1.0}},
      {"KNE", j.knee, {1.0, 0.0, 0.0}},  // lateral epicondyle: on the knee's flexion axis
      {"ANK", j.ankle, {1.0, 0.0, 0.0}},
      {"HEE", {0.10, 0.035 * kHeight, 0.0}, {0.0, 0.0, -1.0}},  // level with the toe marker
      {"TOE", {0.097, 0.02, 0.14}, {0.0, 1.0, 0.0}},
      {"MT5", {0.11, 0.02, 0.12}, {1.0, 0.3, 0.0}},
  };
  std::vector<Landmark> out;
  for (const auto& s : left) {
    out.push_back({"L" + s.name, s.anchor, s.direction.normalized()});
    out.push_back({"R" + s.name, mirror(s.anchor), mirror(s.direction).normalized()});
  }
  // Asymmetric pairs (RUPA, RTHI and RSHN at other heights than their left twins, as in CMU's
  // trials) and the midline.
  const Vector3d rshoulder = mirror(j.shoulder), relbow = mirror(j.elbow);
  const Vector3d rhip = mirror(j.hip), rknee = mirror(j.knee), rankle = mirror(j.ankle);
  out.push_back({"LUPA", along(j.shoulder, j.elbow, 0.5), Vector3d(0, 1, 0)});
  out.push_back({"RUPA", along(rshoulder, relbow, 0.4), Vector3d(0, 1, 0)});
  out.push_back({"LTHI", along(j.hip, j.knee, 0.6), Vector3d(1, 0, 0.15).normalized()});
  out.push_back({"RTHI", along(rhip, rknee, 0.325), Vector3d(-1, 0, 0.15).normalized()});
  out.push_back({"LSHN", along(j.knee, j.ankle, 0.5), Vector3d(0.97, 0, 0.26).normalized()});
  out.push_back({"RSHN", along(rknee, rankle, 0.35), Vector3d(-0.97, 0, 0.26).normalized()});
  // The trunk's midline and the scapula by the landmark rules' shares of the height (the
  // xiphoid 0.09 of it below the jugular notch, T10 at 0.715, the scapula marker 0.055 out at
  // 0.775).
  const double clavicle = 1.41;
  out.push_back({"C7", {0.0, 1.47, 0.0}, {0.0, 0.0, -1.0}});
  out.push_back({"T10", {0.0, 0.715 * kHeight, 0.0}, {0.0, 0.0, -1.0}});
  out.push_back({"CLAV", {0.0, clavicle, 0.0}, {0.0, 0.0, 1.0}});
  out.push_back({"STRN", {0.0, clavicle - 0.09 * kHeight, 0.0}, {0.0, 0.0, 1.0}});
  out.push_back({"RBAC", {-0.055 * kHeight, 0.775 * kHeight, 0.0}, {0.0, 0.0, -1.0}});
  return out;
}

}  // namespace

BodyPlan canonical_plan() {
  const Joints joints;
  BodyPlan plan;
  Skeleton& sk = plan.skeleton;
  sk.name = "synth";
  sk.metres_per_unit = 1.0;
  sk.root_order = {Dof::TX, Dof::TY, Dof::TZ, Dof::RX, Dof::RY, Dof::RZ};
  sk.root_position = Vector3d::Zero();  // as in CMU files: the AMC root translation is absolute
  std::map<std::string, Vector3d> end_of;
  for (const auto& spec : bone_specs(joints)) {
    Bone bone;
    bone.name = spec.name;
    bone.parent = spec.parent[0] ? sk.find(spec.parent) : -1;
    const Vector3d start = bone.parent < 0 ? joints.pelvis : end_of.at(spec.parent);
    const Vector3d offset = spec.end - start;
    bone.length = offset.norm();
    if (bone.length > 0) bone.direction = offset / bone.length;
    bone.axis = spec.axis;
    bone.dofs = spec.dofs;
    end_of[spec.name] = bone.parent < 0 ? joints.pelvis : spec.end;
    sk.bones.push_back(bone);
    plan.part_of_bone.push_back(spec.part);
  }
  sk.bones[0].length = 0.0;
  sk.bones[0].direction = Vector3d::UnitY();

  plan.rest.assign(sk.bones.size(), {});
  for (std::size_t b = 0; b < sk.bones.size(); ++b)
    plan.rest[b].assign(sk.bones[b].dofs.size(), 0.0);
  plan.rest[0] = {joints.pelvis.x(), joints.pelvis.y(), joints.pelvis.z(), 0.0, 0.0, 0.0};

  plan.primitives = primitives(joints);
  plan.floor_blend = 0.012;

  for (const auto& s : skin_specs(joints)) {
    plan.skin.push_back({sk.find(s.bone), s.a, s.b, s.radius});
    if (s.mirrored_side) {
      std::string right = s.bone;
      right[0] = 'r';
      plan.skin.push_back({sk.find(right), mirror(s.a), mirror(s.b), s.radius});
    }
  }
  plan.landmarks = landmarks(joints);
  return plan;
}

}  // namespace registration::synth::detail
