# The client programs: thin mains over the component libraries, one folder each; all land
# in build/bin/. The service, simulator and logger mains live with their components.
add_subdirectory(bench)   # sgad-bench
add_subdirectory(demos)   # sgad-demos
add_subdirectory(keygen)  # sgad-keygen
add_subdirectory(ping)    # sgad-ping
add_subdirectory(relay)   # sgad-relay
add_subdirectory(spy)     # sgad-spy
add_subdirectory(top)     # sgad-top
add_subdirectory(train)   # sgad-train
add_subdirectory(rollout)  # sgad-rollout
