# The Python package `pgmreg` (pybind11): built into <build>/python/pgmreg, installed into the
# interpreter's site-packages under the install prefix.
# Debian's interpreter, which the install script's python3-* packages serve, unless told another
# (-DPython3_EXECUTABLE=...): a pyenv or venv python earlier on the PATH would lack them.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.8 COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "pgmreg: no Python bindings (needs pybind11-dev and python3-dev)")
  return()
endif()

# The static libraries go into a shared module.
set_target_properties(pgm registration PROPERTIES POSITION_INDEPENDENT_CODE ON)

# NO_EXTRAS: no link-time optimisation (its serial-LTRANS warning) and no stripping.
pybind11_add_module(_pgmreg NO_EXTRAS src/module.cpp src/pgm_module.cpp src/learn_module.cpp
                    src/registration_module.cpp)
target_link_libraries(_pgmreg PRIVATE pgm registration pgmreg_warnings)
# The bindings are thin wrappers, and pybind11 at -O3 takes minutes of CI to compile.
target_compile_options(_pgmreg PRIVATE -O1)
set(PGMREG_PYTHON_DIR ${CMAKE_CURRENT_BINARY_DIR})
set_target_properties(_pgmreg PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PGMREG_PYTHON_DIR}/pgmreg)
configure_file(pgmreg/__init__.py ${PGMREG_PYTHON_DIR}/pgmreg/__init__.py COPYONLY)

set(PGMREG_PYTHON_INSTALL_DIR
    ${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages/pgmreg
    CACHE STRING "where the pgmreg Python package is installed, under the prefix")
install(TARGETS _pgmreg LIBRARY DESTINATION ${PGMREG_PYTHON_INSTALL_DIR})
install(FILES pgmreg/__init__.py DESTINATION ${PGMREG_PYTHON_INSTALL_DIR})

# The Python tests (pytest), run by ctest with the built package first on the path.
if(PGMREG_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy"
                  RESULT_VARIABLE pgmreg_pytest_missing OUTPUT_QUIET ERROR_QUIET)
  if(pgmreg_pytest_missing)
    message(STATUS "pgmreg: Python tests not run (needs python3-pytest and python3-numpy)")
  else()
    add_test(NAME python.pytest
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/tests
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set(pgmreg_pytest_env "PYTHONPATH=${PGMREG_PYTHON_DIR}")
    if(TARGET mocapreg)  # one test compares with the tool's answer
      list(APPEND pgmreg_pytest_env "PGMREG_MOCAPREG=$<TARGET_FILE:mocapreg>")
    endif()
    if(TARGET pgm-learn)
      list(APPEND pgmreg_pytest_env "PGMREG_PGM_LEARN=$<TARGET_FILE:pgm-learn>")
    endif()
    set_tests_properties(python.pytest PROPERTIES ENVIRONMENT "${pgmreg_pytest_env}"
                                                  LABELS "unit;python")
  endif()
endif()
