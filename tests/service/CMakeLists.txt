# Tests of the policy service (service/): samplers, the service core and its LCM node.
add_subdirectory(samplers)
add_subdirectory(server)
add_subdirectory(lcm)
