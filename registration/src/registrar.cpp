#include "registration/registrar.hpp"

#include "pgm/error.hpp"
#include "registration/mesh_priors.hpp"

namespace registration {

Method method_from_string(const std::string& name) {
  for (Method m : {Method::Auto, Method::Paper, Method::Articulated, Method::BodyFit})
    if (name == to_string(m)) return m;
  throw pgm::Error("unknown method \"" + name + "\" (known: auto, paper, articulated, bodyfit)");
}

const char* to_string(Method method) {
  switch (method) {
    case Method::Auto:
      return "auto";
    case Method::Paper:
      return "paper";
    case Method::Articulated:
      return "articulated";
    case Method::BodyFit:
      return "bodyfit";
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
  validate(options.bodyfit);
}

bool wants_mesh_places(const RegistrationOptions& options) {
  const bool may_fit = options.method == Method::Auto || options.method == Method::BodyFit;
  return may_fit && options.bodyfit.mesh_places && options.bodyfit.places.empty();
}

Registrar::Registrar(const TriMesh& mesh, std::vector<int> candidates, MarkerSet set,
                     std::map<std::string, int> priors, RegistrationOptions options)
    : surface_(mesh, std::move(candidates)), set_(std::move(set)), options_(std::move(options)) {
  validate(options_);
  priors_ = first_step_priors(priors, set_, surface_);
  // The body fit's places from the mesh, for the markers the priors do not name.
  std::map<std::string, int> places = options_.bodyfit.places;
  if (wants_mesh_places(options_)) {
    const CompletedPriors completed =
        complete_priors(mesh, surface_.candidates(), priors, set_.markers());
    places = completed.added;
    if (options_.progress) options_.progress(completed.note);
  }
  for (const auto& [m, v] : first_step_priors(places, set_, surface_, 0))
    if (!priors_.count(m)) places_[m] = v;
}

Registration Registrar::run(const MarkerFrame& frame, const BoneRotations* bones) const {
  const Method method = options_.method != Method::Auto ? options_.method
                        : bones                         ? Method::Articulated
                                                        : Method::BodyFit;
  switch (method) {
    case Method::Auto:
      break;
    case Method::Paper:
      return register_paper(surface_, set_, priors_, frame, bones, options_.paper,
                            options_.progress);
    case Method::Articulated:
      return register_articulated(surface_, set_, priors_, frame, bones, options_.paper,
                                  options_.articulated, options_.progress);
    case Method::BodyFit:
      return register_bodyfit(surface_, set_, priors_, frame, options_.paper, options_.bodyfit,
                              places_, options_.progress);
  }
  throw pgm::Error("unknown registration method");
}

}  // namespace registration
