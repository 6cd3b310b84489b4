# sgad_transport: typed LCM publish/subscribe behind a small interface (LCM stays
# private to this library), every message checked against its schema before decoding,
# authenticated messages with a deployment key, and the link probe sgad-ping is built on.
add_library(sgad_transport transport.cc udpm_receiver.cc udpm_sender.cc wire_check.cc handle_guard.cc auth.cc link_probe.cc process_config.cc event_log.cc)
target_include_directories(sgad_transport PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_transport PUBLIC sgad_config PRIVATE sgad_stats sgad_lcmtypes sgad_json lcm::lcm
                      sodium::sodium fmt::fmt spdlog::spdlog)
