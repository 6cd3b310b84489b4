# sgad_logger_config: the logger's config struct (logger_config.h), header only.
add_library(sgad_logger_config INTERFACE)
target_include_directories(sgad_logger_config INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_logger_config INTERFACE sgad_config)

# sgad_logger: records every sgad channel into robomimic-style HDF5 (and an LCM event log).
add_library(sgad_logger episode_log.cc env_args.cc logger_node.cc)
target_include_directories(sgad_logger PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_logger PUBLIC sgad_robomimic sgad_transport sgad_config sgad_logger_config
                      sgad_message_types
                      PRIVATE sgad_messages sgad_check sgad_lcmtypes sgad_json yaml-cpp fmt::fmt
                      spdlog::spdlog)

sgad_add_executable(sgad-logger main.cc)
target_link_libraries(sgad-logger PRIVATE sgad_logger sgad_config CLI11::CLI11 spdlog::spdlog)
