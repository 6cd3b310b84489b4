# sgad_kernels: batch-invariant float32 matrix and activation kernels of the networks,
# vectorized with Google Highway for every instruction set and dispatched at run time.
find_package(hwy REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

add_library(sgad_kernels kernels.cc)
target_include_directories(sgad_kernels PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_kernels PUBLIC sgad_check PRIVATE hwy::hwy OpenMP::OpenMP_CXX)
