# sgad_sim_lcm: one simulator client on LCM (message translation and the two clocks).
add_library(sgad_sim_lcm sim_node.cc)
target_include_directories(sgad_sim_lcm PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_sim_lcm PUBLIC sgad_simulator sgad_sim_config sgad_transport sgad_message_types
                      PRIVATE sgad_messages sgad_check fmt::fmt spdlog::spdlog)
