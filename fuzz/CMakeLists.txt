# libFuzzer targets, one per file reader (fuzz_<reader>.cpp), each with a seed corpus that the
# build writes from the project's own generated files (fuzz_seeds.cpp), and a smoke run per
# target in ctest (label "fuzz"). scripts/fuzz runs them for hours.
#
# Coverage comes from compiling everything with -fsanitize=fuzzer-no-link (the `fuzz` preset);
# only the targets link libFuzzer's main with -fsanitize=fuzzer.

include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS -fsanitize=fuzzer)
check_cxx_source_compiles([[
#include <cstddef>
#include <cstdint>
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }
]] PGMREG_HAVE_LIBFUZZER)
unset(CMAKE_REQUIRED_FLAGS)

if(NOT PGMREG_HAVE_LIBFUZZER)
  message(STATUS "fuzz: ${CMAKE_CXX_COMPILER_ID} has no -fsanitize=fuzzer (libFuzzer); the fuzz "
                 "targets are not built (use clang: the `fuzz` preset)")
  if(PGMREG_BUILD_TESTS)
    # Says so in the test run too, as a skipped test.
    add_test(NAME fuzz.unavailable
             COMMAND ${CMAKE_COMMAND} -E echo
                     "fuzz targets skipped: ${CMAKE_CXX_COMPILER} has no -fsanitize=fuzzer")
    set_tests_properties(fuzz.unavailable PROPERTIES LABELS "fuzz" SKIP_REGULAR_EXPRESSION "skipped")
  endif()
  return()
endif()

# The seed corpora: seeds/<target>/..., rewritten whenever the generator changes.
add_executable(fuzz_seeds fuzz_seeds.cpp)
target_include_directories(fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR}/pgm/src)
target_link_libraries(fuzz_seeds PRIVATE registration pgmreg_warnings)
set(PGMREG_FUZZ_SEEDS ${CMAKE_CURRENT_BINARY_DIR}/seeds)
add_custom_command(
  OUTPUT ${PGMREG_FUZZ_SEEDS}/.stamp
  COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=0 $<TARGET_FILE:fuzz_seeds>
          ${PGMREG_FUZZ_SEEDS} ${PROJECT_SOURCE_DIR}
  COMMAND ${CMAKE_COMMAND} -E touch ${PGMREG_FUZZ_SEEDS}/.stamp
  DEPENDS fuzz_seeds ${PROJECT_SOURCE_DIR}/registration/data/cmu41.json
          ${PROJECT_SOURCE_DIR}/data/demo/sprinkler.uai
  COMMENT "Writing the fuzz seed corpora")
add_custom_target(fuzz_seed_corpora ALL DEPENDS ${PGMREG_FUZZ_SEEDS}/.stamp)

# Seconds each target runs in the test suite; ctest -j runs several at once.
set(PGMREG_FUZZ_SMOKE_SECONDS 6 CACHE STRING "Seconds per fuzz target in the ctest smoke run")

file(GLOB FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
list(REMOVE_ITEM FUZZ_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds.cpp)
foreach(source ${FUZZ_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                                             ${PROJECT_SOURCE_DIR}/pgm/src
                                             ${PROJECT_SOURCE_DIR}/registration/src)
  target_link_libraries(${name} PRIVATE registration pgmreg_warnings)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(${name} fuzz_seed_corpora)
  if(PGMREG_BUILD_TESTS)
    # A short run from the seeds; new inputs go to a scratch corpus, anything found to
    # smoke/<target>/ (crash-*, leak-*, timeout-*, oom-*), and the test fails.
    set(smoke ${CMAKE_CURRENT_BINARY_DIR}/smoke/${name})
    add_test(NAME fuzz.${name}
             COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
                     bash ${CMAKE_CURRENT_SOURCE_DIR}/smoke.sh $<TARGET_FILE:${name}> ${smoke}
                     ${PGMREG_FUZZ_SEEDS}/${name} ${PGMREG_FUZZ_SMOKE_SECONDS})
    set_tests_properties(fuzz.${name} PROPERTIES LABELS "fuzz" TIMEOUT 300)
  endif()
endforeach()
