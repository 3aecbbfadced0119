// The fixed vocabularies of the generated body: body parts and the CMU 41-marker set.

#include <array>

#include "registration/synth.hpp"

namespace registration::synth {

const std::string& part_name(BodyPart part) {
  static const std::array<std::string, kNumBodyParts> names{
      "head",       "torso",           "pelvis",        "left_upper_arm", "left_forearm",
      "left_hand",  "right_upper_arm", "right_forearm", "right_hand",     "left_thigh",
      "left_shank", "left_foot",       "right_thigh",   "right_shank",    "right_foot"};
  return names.at(static_cast<std::size_t>(part));
}

const std::vector<std::string>& cmu41_marker_names() {
  static const std::vector<std::string> names{
      "LFHD", "RFHD", "LBHD", "RBHD", "C7",   "T10",  "CLAV", "STRN", "RBAC", "LSHO", "LUPA",
      "LELB", "LFRM", "LWRA", "LWRB", "LFIN", "RSHO", "RUPA", "RELB", "RFRM", "RWRA", "RWRB",
      "RFIN", "LFWT", "RFWT", "LBWT", "RBWT", "LTHI", "LKNE", "LSHN", "LANK", "LHEE", "LTOE",
      "LMT5", "RTHI", "RKNE", "RSHN", "RANK", "RHEE", "RTOE", "RMT5"};
  return names;
}

const std::vector<std::string>& default_prior_markers() {
  // Each limb gets a marker beside its connecting one (the elbows, the knees), so the rotation
  // rule has a reference marker m_s in every part (seed paper 3.3: "at least one marker for each
  // body part").
  static const std::vector<std::string> names{"CLAV", "STRN", "C7",   "T10",  "LFWT", "RFWT",
                                              "LBWT", "RBWT", "LSHO", "RSHO", "LFHD", "RFHD",
                                              "LELB", "RELB", "LKNE", "RKNE"};
  return names;
}

}  // namespace registration::synth
