sgad_add_executable(sgad-sim main.cc)
target_link_libraries(sgad-sim PRIVATE sgad_sim_lcm sgad_simulator sgad_config CLI11::CLI11 fmt::fmt spdlog::spdlog)
