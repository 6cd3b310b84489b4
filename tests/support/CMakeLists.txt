# sgad_test_support: helpers for tests only (private network namespaces for udpm tests).
add_library(sgad_test_support STATIC netns_lab.cc)
target_include_directories(sgad_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_test_support PUBLIC fmt::fmt)
