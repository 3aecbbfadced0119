find_package(benchmark REQUIRED)
file(GLOB PGM_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pgm_*.cpp)
# The message benchmarks take their points from the generated body of the registration library.
if(NOT TARGET registration)
  list(FILTER PGM_BENCH_SOURCES EXCLUDE REGEX "pgm_message_bench\\.cpp$")
endif()
if(PGM_BENCH_SOURCES)
  add_executable(pgm_bench ${PGM_BENCH_SOURCES})
  target_include_directories(pgm_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/pgm/src)
  target_compile_definitions(pgm_bench PRIVATE PGMREG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(pgm_bench PRIVATE pgm benchmark::benchmark pgmreg_warnings)
  if(TARGET registration)
    target_link_libraries(pgm_bench PRIVATE registration)
    # BM_Bound/vector_loop is the compiler's own vectorised loop, and GCC vectorises sqrt only
    # without errno (pgm's own sources are compiled the same way, pgm/CMakeLists.txt).
    set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/pgm_message_bench.cpp
                                PROPERTIES COMPILE_OPTIONS -fno-math-errno)
  endif()
endif()

# Scores pgm-infer answers against reference answers (used by scripts/uai-sweep).
add_executable(uai_score uai_score.cpp)
target_link_libraries(uai_score PRIVATE pgm pgmreg_warnings)

# The registration: frames on the generated 24,000-vertex body, and the subjects suite on the
# shared data (skipped without it).
if(TARGET registration)
  add_executable(registration_bench registration_bench.cpp)
  target_link_libraries(registration_bench PRIVATE registration benchmark::benchmark pgmreg_warnings)
  target_compile_definitions(registration_bench PRIVATE PGMREG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
