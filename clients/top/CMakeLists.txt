# sgad-top: a live terminal monitor of the policies and simulators on the LCM network.
# sgad_top is its library (model, view, receiver, terminal); the main is thin.
add_library(sgad_top top_model.cc top_view.cc top_monitor.cc terminal.cc)
target_include_directories(sgad_top PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_top PUBLIC sgad_transport sgad_config sgad_message_types sgad_json
                      PRIVATE sgad_messages sgad_lcmtypes sgad_check yaml-cpp fmt::fmt)

sgad_add_executable(sgad-top main.cc)
target_link_libraries(sgad-top PRIVATE sgad_top sgad_config CLI11::CLI11 spdlog::spdlog)
