# sgad_pool: a persistent fork-join worker pool (short spin, then sleep) shared by the
# policy's column shards and the service's request shares.
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Threads REQUIRED)
add_library(sgad_pool worker_pool.cc)
target_include_directories(sgad_pool PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_pool PUBLIC sgad_check Threads::Threads PRIVATE OpenMP::OpenMP_CXX)
