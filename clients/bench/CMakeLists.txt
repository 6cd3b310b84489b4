# sgad-bench: benchmarks over the component libraries.
add_library(sgad_bench sampler_bench.cc lcm_bench.cc policy_bench.cc auth_bench.cc soak_bench.cc)
target_include_directories(sgad_bench PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_bench PUBLIC sgad_samplers sgad_model sgad_training sgad_stats
                      PRIVATE sgad_check sgad_policy_lcm sgad_transport sgad_config sgad_lcmtypes sgad_json fmt::fmt)
sgad_add_executable(sgad-bench main.cc)
target_link_libraries(sgad-bench PRIVATE sgad_bench sgad_model sgad_simulator sgad_config CLI11::CLI11 fmt::fmt)
