# Executables: thin mains over the component libraries, one folder each; all land in build/bin/.
add_subdirectory(bench)   # sgad-bench
add_subdirectory(demos)   # sgad-demos
add_subdirectory(logger)  # sgad-logger
add_subdirectory(ping)    # sgad-ping
add_subdirectory(policy)  # sgad-policy
add_subdirectory(sim)     # sgad-sim
add_subdirectory(spy)     # sgad-spy
add_subdirectory(train)   # sgad-train
add_subdirectory(rollout)  # sgad-rollout
