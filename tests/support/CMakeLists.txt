# sgad_test_support: helpers for tests only (private network namespaces for udpm tests,
# a tiny policy checkpoint), and sgad_test_flood, a misbehaving publisher.
add_library(sgad_test_support STATIC netns_lab.cc tiny_checkpoint.cc)
target_include_directories(sgad_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_test_support PUBLIC fmt::fmt sgad_json PRIVATE sgad_model)

add_executable(sgad_test_flood flooder.cc)
set_target_properties(sgad_test_flood PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
target_link_libraries(sgad_test_flood PRIVATE sgad_transport sgad_lcmtypes sgad_json CLI11::CLI11 fmt::fmt)
target_compile_definitions(sgad_test_support PUBLIC SGAD_BINARY_DIR="${PROJECT_BINARY_DIR}")

add_executable(sgad_test_hostile hostile.cc)
set_target_properties(sgad_test_hostile PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
target_include_directories(sgad_test_hostile PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_test_hostile PRIVATE sgad_transport sgad_lcmtypes sgad_json CLI11::CLI11 fmt::fmt)
add_executable(sgad_test_attack attacker.cc)
set_target_properties(sgad_test_attack PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
target_link_libraries(sgad_test_attack PRIVATE sgad_transport sgad_lcmtypes sgad_json CLI11::CLI11)

