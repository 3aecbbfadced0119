#include "registration/registrar.hpp"

#include "pgm/error.hpp"

namespace registration {

Method method_from_string(const std::string& name) {
  if (name == "paper") return Method::Paper;
  if (name == "articulated") return Method::Articulated;
  throw pgm::Error("unknown method \"" + name + "\" (known: paper, articulated)");
}

const char* to_string(Method method) {
  switch (method) {
    case Method::Paper:
      return "paper";
    case Method::Articulated:
      return "articulated";
  }
  return "?";
}

const PlacedMarker* Registration::find(const std::string& name) const {
  for (const PlacedMarker& m : markers)
    if (m.name == name) return &m;
  return nullptr;
}

void validate(const RegistrationOptions& options) {
  validate(options.paper);
  validate(options.articulated);
}

Registrar::Registrar(const TriMesh& mesh, std::vector<int> candidates, MarkerSet set,
                     std::map<std::string, int> priors, RegistrationOptions options)
    : surface_(mesh, std::move(candidates)), set_(std::move(set)), options_(std::move(options)) {
  validate(options_);
  priors_ = first_step_priors(priors, set_, surface_);
}

Registration Registrar::run(const MarkerFrame& frame, const BoneRotations* bones) const {
  switch (options_.method) {
    case Method::Paper:
      return register_paper(surface_, set_, priors_, frame, bones, options_.paper,
                            options_.progress);
    case Method::Articulated:
      return register_articulated(surface_, set_, priors_, frame, bones, options_.paper,
                                  options_.articulated, options_.progress);
  }
  throw pgm::Error("unknown registration method");
}

}  // namespace registration
