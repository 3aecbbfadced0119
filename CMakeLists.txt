cmake_minimum_required(VERSION 3.25)
project(pgmreg VERSION 0.1.0 LANGUAGES CXX)

# One repository, two libraries kept apart: pgm (the engine) and registration (the application).
option(PGMREG_BUILD_TESTS "Build the GoogleTest suite" ON)
# The full-size (24,000-state) tests: minutes under the sanitizers, so those builds leave them out.
option(PGMREG_BUILD_LARGE_TESTS "Build the full-size tests (label large)" ON)
option(PGMREG_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(PGMREG_BUILD_APPS "Build the command-line tools" ON)
option(PGMREG_BUILD_REGISTRATION "Build the registration library" ON)
# The Python package (python/), where pybind11 and the Python headers are found.
option(PGMREG_BUILD_PYTHON "Build the Python bindings (needs the registration library)" ON)
# libFuzzer targets for every file reader (fuzz/), built only where the compiler has
# -fsanitize=fuzzer (clang): see the `fuzz` preset.
option(PGMREG_BUILD_FUZZ "Build the libFuzzer targets (needs clang)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(nlohmann_json 3.10 REQUIRED)

# Warnings are errors-in-spirit: the build must stay clean under -Wall -Wextra.
add_library(pgmreg_warnings INTERFACE)
target_compile_options(pgmreg_warnings INTERFACE -Wall -Wextra
  # GCC 12 reports false -Wrestrict warnings inside std::string concatenation (GCC bug 105329).
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>
  # Clang reports each `#pragma omp simd` loop it could not vectorise, which under the sanitizers'
  # instrumentation (the fuzz preset) is all of them: a missed optimisation, not a defect.
  $<$<CXX_COMPILER_ID:Clang>:-Wno-pass-failed>)

add_subdirectory(pgm)
if(PGMREG_BUILD_REGISTRATION)
  add_subdirectory(registration)
endif()
if(PGMREG_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(PGMREG_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PGMREG_BUILD_PYTHON AND PGMREG_BUILD_REGISTRATION)
  add_subdirectory(python)
endif()
if(PGMREG_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(PGMREG_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

# The installed CMake package: find_package(pgmreg) gives pgmreg::pgm (and pgmreg::registration).
install(EXPORT pgmregTargets NAMESPACE pgmreg:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pgmreg)
configure_package_config_file(cmake/pgmregConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/pgmregConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pgmreg)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/pgmregConfigVersion.cmake
                                 COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/pgmregConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/pgmregConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pgmreg)
