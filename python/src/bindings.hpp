#pragma once
// The two halves of the extension module, kept apart as the libraries are.

#include <pybind11/pybind11.h>

namespace pgmreg_python {

void bind_pgm(pybind11::module_& m);           // pgm_module.cpp
void bind_learn(pybind11::module_& m);         // learn_module.cpp, into the same pgm module
void bind_registration(pybind11::module_& m);  // registration_module.cpp

}  // namespace pgmreg_python
