#include <string>

#include "pgm/error.hpp"
#include "registration/mesh.hpp"

namespace registration {

LengthUnit length_unit_from_string(const std::string& name) {
  if (name == "auto") return LengthUnit::Auto;
  if (name == "m") return LengthUnit::Metre;
  if (name == "dm") return LengthUnit::Decimetre;
  if (name == "cm") return LengthUnit::Centimetre;
  if (name == "mm") return LengthUnit::Millimetre;
  throw pgm::Error("unknown length unit '" + name + "' (expected auto, m, dm, cm or mm)");
}

double metres_per_unit(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::Metre:
      return 1.0;
    case LengthUnit::Decimetre:
      return 0.1;
    case LengthUnit::Centimetre:
      return 0.01;
    case LengthUnit::Millimetre:
      return 0.001;
    case LengthUnit::Auto:
      break;
  }
  throw pgm::Error("'auto' is not a length unit: resolve it first");
}

const char* to_string(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::Auto:
      return "auto";
    case LengthUnit::Metre:
      return "m";
    case LengthUnit::Decimetre:
      return "dm";
    case LengthUnit::Centimetre:
      return "cm";
    case LengthUnit::Millimetre:
      return "mm";
  }
  return "?";
}

LengthUnit guess_length_unit(double raw_height) {
  // A person is 1.0 to 2.5 m tall: take the unit that puts the raw height in that range.
  for (LengthUnit u :
       {LengthUnit::Metre, LengthUnit::Decimetre, LengthUnit::Centimetre, LengthUnit::Millimetre}) {
    const double h = raw_height * metres_per_unit(u);
    if (h >= 1.0 && h <= 2.5) return u;
  }
  throw pgm::Error("cannot tell the mesh's length unit from its height of " +
                   std::to_string(raw_height) +
                   " (no unit makes it 1.0 to 2.5 m tall); give --mesh-units");
}

}  // namespace registration
