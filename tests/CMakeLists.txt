find_package(GTest REQUIRED)
include(GoogleTest)

# Tests find the shared real data through a path relative to the repository root
# (../shared/data); each data test skips with a message when it is absent.
set(PGMREG_TEST_DEFS PGMREG_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PGMREG_BINARY_DIR="${PROJECT_BINARY_DIR}")

file(GLOB PGM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pgm/*.cpp)
# Tests at full size (24,000 states per variable) run in the release build only: under the
# sanitizers they take many minutes.
file(GLOB PGM_LARGE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pgm/large_*.cpp)
list(REMOVE_ITEM PGM_TEST_SOURCES ${PGM_LARGE_TEST_SOURCES})
if(PGM_LARGE_TEST_SOURCES AND PGMREG_BUILD_LARGE_TESTS)
  add_executable(pgm_large_tests ${PGM_LARGE_TEST_SOURCES})
  target_include_directories(pgm_large_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/pgm/src)
  target_compile_definitions(pgm_large_tests PRIVATE ${PGMREG_TEST_DEFS})
  target_link_libraries(pgm_large_tests PRIVATE pgm GTest::gtest_main pgmreg_warnings)
  gtest_discover_tests(pgm_large_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "large;pgm")
endif()
add_executable(pgm_tests ${PGM_TEST_SOURCES})
target_include_directories(pgm_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/pgm/src)
target_compile_definitions(pgm_tests PRIVATE ${PGMREG_TEST_DEFS})
target_link_libraries(pgm_tests PRIVATE pgm GTest::gtest_main pgmreg_warnings)
gtest_discover_tests(pgm_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit;pgm")

if(PGMREG_BUILD_REGISTRATION)
  file(GLOB REG_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/registration/*.cpp)
  if(REG_TEST_SOURCES)
    add_executable(registration_tests ${REG_TEST_SOURCES})
    target_include_directories(registration_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                                                          ${PROJECT_SOURCE_DIR}/registration/src)
    target_compile_definitions(registration_tests PRIVATE ${PGMREG_TEST_DEFS})
    target_link_libraries(registration_tests PRIVATE registration GTest::gtest_main nlohmann_json::nlohmann_json
                                                     pgmreg_warnings)
    gtest_discover_tests(registration_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit;registration")
  endif()
endif()

file(GLOB CLI_TEST_SCRIPTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
if(PGMREG_BUILD_APPS)
  foreach(script ${CLI_TEST_SCRIPTS})
    get_filename_component(name ${script} NAME_WE)
    # mocapreg_*.sh test mocapreg, pgm_learn.sh pgm-learn and pgm-sample, the others pgm-infer.
    if(name MATCHES "^mocapreg")
      if(NOT TARGET mocapreg)
        continue()
      endif()
      set(cli_dir $<TARGET_FILE_DIR:mocapreg>)
    elseif(name STREQUAL "pgm_learn")
      set(cli_dir $<TARGET_FILE_DIR:pgm-learn>)
    else()
      set(cli_dir $<TARGET_FILE_DIR:pgm-infer>)
    endif()
    add_test(NAME cli.${name} COMMAND bash ${script} ${cli_dir} ${PROJECT_SOURCE_DIR})
    set_tests_properties(cli.${name} PROPERTIES LABELS "cli" SKIP_RETURN_CODE 77)
  endforeach()
endif()

# The installed CMake package works for another project (find_package(pgmreg), pgmreg::pgm).
if(PGMREG_BUILD_APPS)
  add_test(NAME install.consumer COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh
                                         ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/consumer-work)
  set_tests_properties(install.consumer PROPERTIES LABELS "install" TIMEOUT 300)
endif()
