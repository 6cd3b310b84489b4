# sgad_policy_lcm: the policy service's LCM node (message translation only).
add_library(sgad_policy_lcm policy_node.cc)
target_include_directories(sgad_policy_lcm PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_policy_lcm PUBLIC sgad_server sgad_service_config sgad_transport
                      PRIVATE sgad_messages sgad_lcmtypes spdlog::spdlog fmt::fmt)
