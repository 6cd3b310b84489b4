find_package(OpenMP REQUIRED COMPONENTS CXX)
sgad_add_catch_test(worker_pool_test SOURCES worker_pool_test.cc LIBS sgad_pool OpenMP::OpenMP_CXX)
