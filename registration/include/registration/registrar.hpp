#pragma once
// One entry point that registers frames by a chosen method, as pgm::solve picks an algorithm:
// the candidate surface and the first step's priors are checked and built once per mesh, then
// each frame goes to register_paper (paper.hpp), register_articulated (articulated.hpp) or
// register_bodyfit (bodyfit.hpp).

#include <map>
#include <string>
#include <vector>

#include "registration/articulated.hpp"
#include "registration/bodyfit.hpp"
#include "registration/bone_rotations.hpp"
#include "registration/marker_set.hpp"
#include "registration/markers.hpp"
#include "registration/mesh.hpp"
#include "registration/paper.hpp"
#include "registration/registration.hpp"
#include "registration/surface.hpp"

namespace registration {

struct RegistrationOptions {
  Method method = Method::Auto;
  PaperOptions paper;              // the paper's method, and the other methods' start
  ArticulatedOptions articulated;  // read by the articulated method only
  BodyFitOptions bodyfit;          // read by the body fit only
  Progress progress;               // one line per step, when set
};
// Throws pgm::Error for a bad option of either method.
void validate(const RegistrationOptions& options);
// Whether the body fit may run and should take its places from the mesh's proposals (none given).
bool wants_mesh_places(const RegistrationOptions& options);

class Registrar {
 public:
  // `candidates`: the vertices markers may land on (e.g. vertices_of_groups), distinct. `priors`:
  // marker name -> vertex for the first step. Throws pgm::Error naming an unknown marker, a vertex
  // that is out of range or not a candidate, fewer than three priors, or a bad option.
  Registrar(const TriMesh& mesh, std::vector<int> candidates, MarkerSet set,
            std::map<std::string, int> priors, RegistrationOptions options = {});

  // Registers one frame. `bones` (optional): bone_rotations for this frame (Method::Auto then
  // runs the articulated method, else the body fit). Throws pgm::Error
  // when fewer than three prior markers are present in the frame, or when `bones` lacks the bone
  // of a part or a segment.
  Registration run(const MarkerFrame& frame, const BoneRotations* bones = nullptr) const;

  const MarkerSet& marker_set() const { return set_; }
  const RegistrationOptions& options() const { return options_; }
  const CandidateSurface& surface() const { return surface_; }
  double height() const { return surface_.height(); }

 private:
  CandidateSurface surface_;
  MarkerSet set_;
  RegistrationOptions options_;
  FirstStepPriors priors_;
  FirstStepPriors places_;  // the body fit's: the mesh's proposals for markers priors_ lacks
};

}  // namespace registration
