#pragma once
// The body-fit method, for a subject who is another person than the mesh, from the markers
// alone: the paper's answer (paper.hpp), then the template's segments (pelvis, chest, head, upper
// arm, forearm, hand, thigh, shank, foot: the marker set's segments) fitted to the frame as one
// jointed body, each by its own rotation, shift and scale (a limb's inner segments also by a
// stretch along the bone: a subject's limbs are longer or shorter for their girth than the
// template's), all at once by Gauss-Newton ICP:
//  - every marker one marker offset off the skin (point to plane; the offset is fitted),
//  - neighbouring segments agree where they meet: at a marker both carry (knee, elbow, ankle,
//    wrist), at an estimated joint centre (the marker set's shoulder and neck joints) or at the
//    hip centre, from the waist markers by Harrington's regression (segments named left_thigh
//    and right_thigh; LFWT, RFWT and LBWT or RBWT, or one front marker and both back ones, or
//    both front ones and the chest's front direction); where the marker two segments share is
//    missing, at the marker set's stand-in joint (the elbow from FRM and the wrist bar),
//  - a segment turns little against its parent (a prior that gives way to a deep bend) and keeps
//    its parent's scale unless the markers say otherwise, and the prior markers' answers and
//    the other markers' places on the template (`places`: the mesh's proposals) hold the body
//    from sliding along the skin, which the distance to the skin leaves free along a limb;
//    shanks and forearms start lined up with their parent, as the template's limbs are
//    straight in its rest pose.
// Three such fits (the weights, looser and stiffer priors): the main and the stiffer one are
// averaged (the looser one only says where the markers do not pin the body); the answer is the
// exact max-product MRF of eq. 1 around the fitted marker points and eq. 2 with the fitted
// body's distances between markers that share a segment, on their minimum spanning tree. A
// marker's confidence comes from its misfit, its segments' joint gaps, how far the fits disagree
// about it, how far it lies from where the fit started it (a prior's answer or the mesh's
// proposed place) and how far down the body tree it hangs.

#include <map>
#include <string>
#include <vector>

#include "registration/paper.hpp"

namespace registration {

struct BodyFitOptions {
  double marker_offset = 0.011;   // metres: the fitted offset starts here, pulled weakly to it
  double fit_sigma_frac = 0.008;  // eq. 1 around the fitted points, fraction of the height
  double fit_delta_frac = 0.01;   // eq. 2 within segments, fraction of the height
  // The final answer of a marker that held the fit (a prior, a place) is sought round the fit's
  // point moved this share of the way to where the fit started it (0: round the fit alone;
  // chosen on the development half: 0.2, where rough places lose nothing and near ones gain).
  double start_pull = 0.2;
  // The prior markers whose answers hold the body from sliding along the skin (marker names;
  // empty: every prior). The others still start the fit.
  std::vector<std::string> holding_priors;
  // Markers the given priors do not name get places on the template that the mesh proposes
  // (complete_priors in mesh_priors.hpp; Registrar), which start and hold the fit.
  bool mesh_places = true;
  // Given places (marker -> vertex) instead of the mesh's proposals, where not empty.
  std::map<std::string, int> places;
};

// Throws pgm::Error for a marker offset outside 0-0.05 m, a fraction that is not positive or a
// start pull outside 0-1.
// (A holding prior the marker set does not have is refused by register_bodyfit.)
void validate(const BodyFitOptions& options);

// Registers one frame: register_paper with `start` (without bone rotations: the body fit uses
// the markers alone), then the body fit. `places`: marker -> vertex on the template for markers
// the priors do not name (the mesh's proposals, complete_priors in mesh_priors.hpp; may be
// empty): they start and hold the fit as the priors' answers do. Throws as register_paper does.
Registration register_bodyfit(const CandidateSurface& surface, const MarkerSet& set,
                              const FirstStepPriors& priors, const MarkerFrame& frame,
                              const PaperOptions& start, const BodyFitOptions& options,
                              const FirstStepPriors& places = {}, const Progress& progress = {});

}  // namespace registration
