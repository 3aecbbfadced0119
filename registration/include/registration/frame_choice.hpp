#pragma once
// Which frames of a trial to register: the seed paper (section 4) gets its best results from
// frames whose limbs are least bent; several frames fused need poses that differ. And the frame
// specs that name them ("auto", an index, "A:B:STEP", "auto:N").

#include "registration/marker_set.hpp"
#include "registration/markers.hpp"

#include <string>
#include <vector>

namespace registration {

// Limb flexion of one frame: the sum over the marker set's limbs (proximal, joint, distal) of
// pi minus the angle at the joint (radians; 0 for straight limbs). Negative when a limb marker
// is missing from the frame.
double limb_flexion(const MarkerTrial& trial, std::size_t frame, const MarkerSet& set);

// The frame with the least limb flexion among those where every limb marker is present, the
// first of equals. With no such frame (or a marker set without limbs): the frame where the most
// marker-set markers are present. Throws pgm::Error for a trial without frames.
std::size_t least_flexion_frame(const MarkerTrial& trial, const MarkerSet& set);

// `count` frames whose poses differ most (for --frames auto:N): farthest-point sampling over the
// limbs' bends, starting from the least bent frame, among frames where every limb marker is
// present; fewer when fewer frames qualify; evenly spaced frames when none does. In increasing
// order. Throws pgm::Error for a trial without frames or a count of 0.
std::vector<std::size_t> diverse_frames(const MarkerTrial& trial, const MarkerSet& set,
                                        std::size_t count);

// A frame: its 0-based index, or "auto" (least_flexion_frame). Throws pgm::Error for anything
// else, or for an index out of the trial (naming `file`, the trial's).
std::size_t parse_frame(const std::string& spec, const MarkerTrial& trial, const MarkerSet& set,
                        const std::string& file);
// Frames: "A:B" or "A:B:STEP" (0-based, B excluded and left out for the end, STEP 1 when left
// out), or "auto:N" (diverse_frames). Throws pgm::Error for anything else, or when no frame is
// selected (naming `file`).
std::vector<std::size_t> parse_frame_range(const std::string& spec, const MarkerTrial& trial,
                                           const MarkerSet& set, const std::string& file);

}  // namespace registration
