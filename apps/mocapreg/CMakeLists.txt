file(GLOB MOCAPREG_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(mocapreg ${MOCAPREG_SOURCES})
target_link_libraries(mocapreg PRIVATE registration CLI11::CLI11 OpenMP::OpenMP_CXX pgmreg_warnings)
install(TARGETS mocapreg RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
