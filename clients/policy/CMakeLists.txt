sgad_add_executable(sgad-policy main.cc)
target_link_libraries(sgad-policy PRIVATE sgad_policy_lcm sgad_config CLI11::CLI11 spdlog::spdlog)
