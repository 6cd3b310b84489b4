# sgad-relay: a seeded user-space network emulator (loss and delay) between LCM URLs.
# sgad_relay is its library (the hub); the main is thin.
add_library(sgad_relay relay.cc)
target_include_directories(sgad_relay PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_relay PUBLIC sgad_transport PRIVATE sgad_check)

sgad_add_executable(sgad-relay main.cc)
target_link_libraries(sgad-relay PRIVATE sgad_relay sgad_json CLI11::CLI11)
