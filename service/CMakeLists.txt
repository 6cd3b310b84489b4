# The policy service: inference-time samplers, the service core, its LCM node and the
# sgad-policy executable. The learned policy itself is sgad_model (model/).
add_subdirectory(samplers)
add_subdirectory(server)
add_subdirectory(lcm)

sgad_add_executable(sgad-policy main.cc)
target_link_libraries(sgad-policy PRIVATE sgad_policy_lcm sgad_config CLI11::CLI11 spdlog::spdlog)
