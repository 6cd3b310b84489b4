# sgad-rollout: scripted rollout sweeps over LCM (library: sweep, episode driver, child
# processes, summaries, Slurm array jobs; executable: the command line).
add_library(sgad_rollout rollout.cc child_process.cc slurm.cc)
target_include_directories(sgad_rollout PUBLIC ${PROJECT_SOURCE_DIR})
# Config and message libraries, and the sampler registry (its settings and traits): the
# processes it starts get their configs as YAML, so it links no policy node, simulator or
# MuJoCo.
target_link_libraries(sgad_rollout
  PUBLIC sgad_transport sgad_stats sgad_config sgad_service_config sgad_message_types
         sgad_samplers
  PRIVATE sgad_messages sgad_sim_config sgad_task_catalog sgad_lcmtypes sgad_json sgad_check fmt::fmt spdlog::spdlog)
sgad_add_executable(sgad-rollout main.cc)
target_link_libraries(sgad-rollout PRIVATE sgad_rollout sgad_config CLI11::CLI11 fmt::fmt)
