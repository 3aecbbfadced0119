#pragma once
// The incremental registration of the seed paper, section 3: markers join in steps; each step is
// a pairwise MRF over the markers so far, shaped as the minimum spanning tree grown from CLAV in
// Prim's order with body-tree distances as weights, with
//   unary     log psi(c_k = i) = -d_i^2 / (2 sigma^2), d_i = |x_i - O_k|             (eq. 1)
//   pairwise  log psi(c_k = i, c_l = j) = -(s D^Z_kl - D^X_ij)^2 / (2 delta^2)       (eq. 2)
// where D^Z is the body-tree distance between the markers, s the marker-to-mesh scale and D^X
// the same body-tree path between vertices i and j (a pgm::DistancePotential when the path is a
// straight line, a pgm::SeparablePotential when it runs through connecting markers' vertices).
// Earlier steps' answers are hard evidence; pgm's exact max-product tree BP gives each step's MAP.
// The first step's O_k are the user's priors (one vertex per marker, once per mesh); later O_k
// come from the rotation rule (prior.hpp).

#include <map>
#include <string>

#include "pgm/pairwise.hpp"
#include "registration/bone_rotations.hpp"
#include "registration/marker_set.hpp"
#include "registration/markers.hpp"
#include "registration/registration.hpp"
#include "registration/surface.hpp"

namespace registration {

struct PaperOptions {
  double delta_frac = 0.02;  // delta of eq. 2 as a fraction of the mesh height (paper: ~0.02)
  double sigma_frac = 0.02;  // sigma of eq. 1 as a fraction of the mesh height
  pgm::MessageKernel kernel = pgm::MessageKernel::Auto;  // of pgm's tree BP
};
// Throws pgm::Error unless both fractions are positive and finite.
void validate(const PaperOptions& options);

// The first step's O_k: marker index (into the marker set) -> candidate vertex.
using FirstStepPriors = std::map<int, int>;
// From marker name -> vertex. Throws pgm::Error naming an unknown marker or a vertex that is out
// of range or not a candidate, or for fewer than `minimum` priors.
FirstStepPriors first_step_priors(const std::map<std::string, int>& priors, const MarkerSet& set,
                                  const CandidateSurface& surface, std::size_t minimum = 3);

// Registers one frame. `bones` (optional): bone_rotations for this frame, the parts' M_p. Throws
// pgm::Error when fewer than three prior markers are present in the frame, or when `bones` lacks
// the bone of a part.
Registration register_paper(const CandidateSurface& surface, const MarkerSet& set,
                            const FirstStepPriors& priors, const MarkerFrame& frame,
                            const BoneRotations* bones, const PaperOptions& options,
                            const Progress& progress = {});

}  // namespace registration
