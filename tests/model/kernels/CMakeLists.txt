# Tests of the batch-invariant kernels (model/kernels/).
find_package(hwy REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
sgad_add_catch_test(sgad_kernels_test SOURCES kernels_test.cc LIBS sgad_kernels hwy::hwy OpenMP::OpenMP_CXX)
