# sgad_server: the policy service core (histories, priors, validation, batching); no LCM.
find_package(OpenMP REQUIRED COMPONENTS CXX)
add_library(sgad_server policy_server.cc)
target_include_directories(sgad_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_server PUBLIC sgad_samplers sgad_config sgad_service_config sgad_message_types
                      PRIVATE sgad_stats sgad_pool OpenMP::OpenMP_CXX)
