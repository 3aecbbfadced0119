// The extension module behind the `pgmreg` package: pgmreg.pgm and pgmreg.registration.

#include "bindings.hpp"

PYBIND11_MODULE(_pgmreg, m) {
  m.doc() = "pgmreg: a discrete graphical-model engine and mocap marker registration";
  pybind11::module_ pgm = m.def_submodule("pgm");
  pgmreg_python::bind_pgm(pgm);
  pgmreg_python::bind_learn(pgm);
  pybind11::module_ registration = m.def_submodule("registration");
  pgmreg_python::bind_registration(registration);
}
