# pgm: the discrete graphical-model engine. It knows nothing about meshes or motion capture.
file(GLOB_RECURSE PGM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(pgm ${PGM_SOURCES})
add_library(pgmreg::pgm ALIAS pgm)
set_target_properties(pgm PROPERTIES EXPORT_NAME pgm OUTPUT_NAME pgmreg_pgm POSITION_INDEPENDENT_CODE ON)
target_include_directories(pgm PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                               PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(pgm PUBLIC cxx_std_20)
# Lets GCC vectorise std::sqrt (otherwise a scalar call that may set errno) in the message
# kernels; nothing in pgm reads errno after a math function. Without -fno-trapping-math GCC
# if-converts the selects of the exp and log polynomials (vector_math.hpp) only with AVX-512's
# masks: the AVX2 and baseline copies of every log-sum-exp loop stayed scalar. It changes no
# result (values are not reordered), only whether FP exception flags may be raised; pgm never
# reads them.
target_compile_options(pgm PRIVATE -fno-math-errno -fno-trapping-math)
# The spatial kernel's vector clones (AVX2, AVX-512) must round like the scalar log_psi: no fused
# multiply-adds, so its values are the reference's bit for bit.
set_source_files_properties(src/potentials/spatial.cpp PROPERTIES COMPILE_OPTIONS
                            "-ffp-contract=off;-fno-trapping-math")
# Boost.Graph (the builders) and Eigen (leaf frames of the spatial kernel) stay out of the public
# headers.
target_link_libraries(pgm PUBLIC OpenMP::OpenMP_CXX PRIVATE $<BUILD_INTERFACE:Boost::boost> $<BUILD_INTERFACE:Eigen3::Eigen> $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>
                                 $<BUILD_INTERFACE:pgmreg_warnings>)
install(TARGETS pgm EXPORT pgmregTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/pgm DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
