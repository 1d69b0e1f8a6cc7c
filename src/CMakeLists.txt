# The engine is one library (talus_lib) that the program, the tests and the benchmarks link.
file(GLOB_RECURSE TALUS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM TALUS_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/app/main.cpp)

add_library(talus_lib STATIC ${TALUS_SOURCES})
target_include_directories(talus_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# No fused multiply-adds anywhere: the SIMD contact lanes must give the scalar law's bits, and
# results must not depend on which instruction set a file was built for.
target_compile_options(talus_lib PUBLIC -ffp-contract=off)
# core/lane4.h's inline helpers return vectors: GCC notes that their ABI differs with and
# without AVX, which matters only for calls across translation units, and there are none.
target_compile_options(talus_lib PUBLIC -Wno-psabi)
target_compile_definitions(talus_lib PRIVATE TALUS_DEFAULT_POTENTIALS="${PROJECT_SOURCE_DIR}/potentials")
target_link_libraries(talus_lib PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX PkgConfig::FFTW3
                                       ${FFTW3_THREADS_LIBRARY} ${VTK_LIBRARIES})

add_executable(talus app/main.cpp)
target_link_libraries(talus PRIVATE talus_lib)
set_target_properties(talus PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# The contact lanes must compute what the scalar contact law computes, bit for bit: no fused
# multiply-adds in their instruction-set clones (GCC's -fopt-info-vec-optimized on this file
# shows that each clone's lane loop is vectorised).
set_source_files_properties(contact/hertz_lanes.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
