# The policy service: inference-time samplers, the service core, its LCM node and the
# sgad-policy executable. The learned policy itself is sgad_model (model/).
# sgad_service_config: the service's config structs (server/server_config.h,
# lcm/policy_node_config.h), header only. The sampler settings in them are defined by the
# sampler registry, so a program that loads them also links sgad_samplers.
add_library(sgad_service_config INTERFACE)
target_include_directories(sgad_service_config INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_service_config INTERFACE sgad_config)

add_subdirectory(samplers)
add_subdirectory(server)
add_subdirectory(lcm)

sgad_add_executable(sgad-policy main.cc)
target_link_libraries(sgad-policy PRIVATE sgad_policy_lcm sgad_config CLI11::CLI11 spdlog::spdlog)
