#pragma once
// The articulated method: the paper's answer (paper.hpp) refined by fitting the marker set's
// segments to the frame as an articulated body. The trunk is fitted first as one rigid body (ICP
// onto the skin moved out by the marker offset), then it alternates, until no marker moves:
//  1. fit the marker set's segments (near-rigid groups such as the forearm, a tree joined at
//     shared markers) as an articulated body: each a rotation (its skeleton bone's when given,
//     else Kabsch) and a translation, all translations by one ICP with the joints held together,
//     the scale searched every round;
//  2. map every marker back onto the template through its segments' fits: y_k;
//  3. solve the MRF of eq. 1 around y_k (sigma = fit_sigma_frac) and eq. 2 with Euclidean
//     distances between markers that share a segment (delta = fit_delta_frac), on their minimum
//     spanning tree, by exact max-product.
// Its confidence per marker comes from how well its segments fit and how firmly they are held.

#include "registration/paper.hpp"

namespace registration {

struct ArticulatedOptions {
  double fit_sigma_frac = 0.008;  // eq. 1 around the fitted points, fraction of the height
  double fit_delta_frac = 0.01;   // eq. 2 within segments, fraction of the height
  int max_fit_iterations = 8;     // rounds of fit and inference
  // A group's rigid fit is used only when its markers end within this RMS distance (fraction of
  // the height) of the offset surface.
  double fit_accept_frac = 0.004;
  // How far markers sit off the skin along the normal (marker radius plus skin and cloth),
  // metres of the subject.
  double marker_offset = 0.012;
  // How strongly a joint marker's two segment maps are pulled to one template point, against
  // one marker's surface fit (1).
  double joint_weight = 1.0;
  // The scale is searched within this fraction of the paper's estimate (0: kept).
  double fit_scale_range = 0.08;
};

// Throws pgm::Error for a marker offset outside 0-0.1 m, a joint weight outside 0-1000 or a scale
// range outside 0-0.5.
void validate(const ArticulatedOptions& options);

// Registers one frame: register_paper with `start`, then the articulated fit. `bones`
// (optional): bone_rotations for this frame, the parts' and the segments' rotations; the MRFs
// use start.kernel. Throws as register_paper does, and when `bones` lacks a segment's bone.
Registration register_articulated(const CandidateSurface& surface, const MarkerSet& set,
                                  const FirstStepPriors& priors, const MarkerFrame& frame,
                                  const BoneRotations* bones, const PaperOptions& start,
                                  const ArticulatedOptions& options, const Progress& progress = {});

}  // namespace registration
