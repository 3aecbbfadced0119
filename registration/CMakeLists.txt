# registration: motion-capture markers onto a mesh. All inference is pgm's.
find_package(tinyobjloader REQUIRED)
find_package(assimp REQUIRED)
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)

file(GLOB_RECURSE REG_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# The built-in marker set is the data file itself, compiled in.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/data/cmu41.json)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/data/cmu41.json CMU41_JSON)
configure_file(src/markers/cmu41_marker_set.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/cmu41_marker_set.cpp @ONLY)
add_library(registration ${REG_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/generated/cmu41_marker_set.cpp)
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
