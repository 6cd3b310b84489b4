# sgad_config: strict layered YAML configs (config.h) and their command-line options (cli.h).
add_library(sgad_config config.cc cli.cc)
target_include_directories(sgad_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_config PUBLIC yaml-cpp CLI11::CLI11 fmt::fmt PRIVATE spdlog::spdlog)
