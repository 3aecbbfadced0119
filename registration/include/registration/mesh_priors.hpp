#pragma once
// Priors proposed from the mesh itself, for a humanoid standing in a rest pose (T- or A-pose,
// arms 0-60 degrees below horizontal): the vertices of the landmarks CMU's marker guide names
// for all 41 markers, found from the surface: its up axis (the one with two legs at one end and a
// head at the other), its front (where the feet point), the trunk's, head's and legs' landmarks
// as the surface's extreme in a direction within a slice at a fraction of the height, and the
// arms' from rings along each arm (limb_rings.hpp): the wrist where the hand starts to widen,
// the elbow half-way to it.

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "registration/mesh.hpp"

namespace registration {

// A signed coordinate axis of the mesh file: "+X", "-Y", "+Z", ...
struct SignedAxis {
  int axis = 1;  // 0 X, 1 Y, 2 Z
  int sign = 1;  // +1 or -1
  Eigen::Vector3d vector() const;
  std::string name() const;
};
// Parses "+X", "-y", "Z" (plus when unsigned); throws pgm::Error otherwise.
SignedAxis signed_axis_from_string(const std::string& text);

struct PriorProposalOptions {
  std::optional<SignedAxis> up, front;  // detected when unset
};

struct PriorProposal {
  std::map<std::string, int> priors;  // marker -> vertex
  SignedAxis up, front;               // as chosen (or given)
  bool up_detected = true, front_detected = true;
  Eigen::Vector3d left = Eigen::Vector3d::UnitX();  // the subject's left: up x front
  double height = 0.0;                              // metres, along up
};

// Proposes the priors among `candidates` (vertices of the mesh; all when empty). Throws
// pgm::Error naming what was not found when the mesh is not one standing humanoid: no axis with
// two legs below and one head above, up and front along the same axis, a landmark with no vertex
// near it, or landmarks in an order no standing body has.
PriorProposal propose_priors(const TriMesh& mesh, const std::vector<int>& candidates,
                             const PriorProposalOptions& options = {});

// The paper's step-1 markers, CLAV STRN C7 T10 LFWT RFWT LSHO RSHO LFHD LKNE RKNE: what a
// registration without a priors file takes from the proposal as priors (step_priors); the
// proposals for the other markers become the body fit's places (complete_priors).
const std::vector<std::string>& paper_prior_markers();
std::map<std::string, int> step_priors(const PriorProposal& proposal);

// Priors a person gave, completed by the mesh's proposal for the markers they do not name (of
// those `known` lists): a marker's template place, even 1-3 cm off, tells the body fit what the
// markers alone cannot, where along a limb's skin it sits (README). Nothing is added where the
// mesh proposes nothing (not a standing humanoid) or where the proposal disagrees with the given
// priors (their median distance above 5% of the height: another orientation, another body);
// `note` says which.
struct CompletedPriors {
  std::map<std::string, int> added;  // marker -> vertex, for the markers `given` lacks
  std::string note;                  // one line: what was added, or why nothing was
};
CompletedPriors complete_priors(const TriMesh& mesh, const std::vector<int>& candidates,
                                const std::map<std::string, int>& given,
                                const std::vector<std::string>& known);
// The same from a proposal already made on `mesh`.
CompletedPriors complete_priors_from(const TriMesh& mesh, const PriorProposal& proposal,
                                     const std::map<std::string, int>& given,
                                     const std::vector<std::string>& known);

}  // namespace registration
