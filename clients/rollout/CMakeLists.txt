# sgad-rollout: scripted rollout sweeps over LCM (library: sweep, episode driver, child
# processes, summaries; executable: the command line).
add_library(sgad_rollout rollout.cc child_process.cc)
target_include_directories(sgad_rollout PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_rollout
  PUBLIC sgad_transport sgad_stats sgad_samplers sgad_config
  PRIVATE sgad_policy_lcm sgad_sim_lcm sgad_simulator sgad_lcmtypes sgad_json fmt::fmt spdlog::spdlog)
sgad_add_executable(sgad-rollout main.cc)
target_link_libraries(sgad-rollout PRIVATE sgad_rollout sgad_config CLI11::CLI11 fmt::fmt)
