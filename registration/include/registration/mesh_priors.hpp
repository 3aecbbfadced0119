#pragma once
// Step-1 priors proposed from the mesh itself, for a humanoid standing in a rest pose (T- or
// A-pose, arms 0-60 degrees below horizontal): the vertices of the landmarks CMU's marker guide
// names for the first step's markers and the paper's (CLAV STRN C7 T10 LFWT RFWT LBWT RBWT LSHO
// RSHO, LFHD RFHD LBHD RBHD, LKNE RKNE), found from the surface: its up axis (the one with two
// legs at one end and a head at the other), its front (where the feet point), and each
// landmark as the surface's extreme in a direction within a slice at a fraction of the height.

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

}  // namespace registration
