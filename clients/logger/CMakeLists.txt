sgad_add_executable(sgad-logger main.cc)
target_link_libraries(sgad-logger PRIVATE sgad_logger sgad_config CLI11::CLI11 spdlog::spdlog)
