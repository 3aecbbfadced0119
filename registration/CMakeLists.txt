# registration: motion-capture markers onto a mesh. All inference is pgm's.
find_package(tinyobjloader REQUIRED)
find_package(assimp REQUIRED)
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)

file(GLOB_RECURSE REG_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# The built-in marker set is the data file itself, compiled in.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/data/cmu41.json)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/data/cmu41.json CMU41_JSON)
configure_file(src/markers/cmu41_marker_set.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/cmu41_marker_set.cpp @ONLY)
# The HTML report's template: web/src/report.js bundled with three.js by esbuild (both from
# web/node_modules, which scripts/install-deps fills from web/package-lock.json), inlined into
# web/src/report.html. Without Node.js or those modules the build has no report.
set(PGMREG_WEB ${PROJECT_SOURCE_DIR}/web)
set(REPORT_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/report_template.cpp)
find_program(PGMREG_NODE node)
if(PGMREG_NODE AND EXISTS ${PGMREG_WEB}/node_modules/esbuild/package.json
   AND EXISTS ${PGMREG_WEB}/node_modules/three/package.json)
  set(REPORT_BUNDLE ${CMAKE_CURRENT_BINARY_DIR}/generated/report.bundle.js)
  add_custom_command(
    OUTPUT ${REPORT_CPP}
    COMMAND ${PGMREG_NODE} ${PGMREG_WEB}/bundle.js ${REPORT_BUNDLE}
    COMMAND ${CMAKE_COMMAND} -DTEMPLATE=${PGMREG_WEB}/src/report.html -DBUNDLE=${REPORT_BUNDLE}
            -DOUT=${REPORT_CPP} -P ${PROJECT_SOURCE_DIR}/cmake/embed_report.cmake
    DEPENDS ${PGMREG_WEB}/bundle.js ${PGMREG_WEB}/src/report.js ${PGMREG_WEB}/src/report.html
            ${PGMREG_WEB}/package-lock.json ${PROJECT_SOURCE_DIR}/cmake/embed_report.cmake
    COMMENT "Bundling the report viewer with three.js into the report template")
  set(PGMREG_HAS_REPORT ON PARENT_SCOPE)
else()
  message(STATUS "pgmreg: no HTML report (needs Node.js and web/node_modules: scripts/install-deps)")
  execute_process(COMMAND ${CMAKE_COMMAND} -DOUT=${REPORT_CPP}
                          -P ${PROJECT_SOURCE_DIR}/cmake/embed_report.cmake)
  set(PGMREG_HAS_REPORT OFF PARENT_SCOPE)
endif()
add_library(registration ${REG_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/generated/cmu41_marker_set.cpp
                         ${REPORT_CPP})
add_library(pgmreg::registration ALIAS registration)
set_target_properties(registration PROPERTIES EXPORT_NAME registration OUTPUT_NAME pgmreg_registration
                                              POSITION_INDEPENDENT_CODE ON)
target_include_directories(registration PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                                        PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${NANOFLANN_INCLUDE_DIR})
target_link_libraries(registration PUBLIC pgm Eigen3::Eigen
                                   PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>
                                           tinyobjloader::tinyobjloader assimp::assimp
                                           $<BUILD_INTERFACE:pgmreg_warnings>)
install(TARGETS registration EXPORT pgmregTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/registration DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES data/cmu41.json DESTINATION ${CMAKE_INSTALL_DATADIR}/pgmreg/marker_sets)
