sgad_add_executable(sgad-keygen main.cc)
target_link_libraries(sgad-keygen PRIVATE sgad_transport CLI11::CLI11)
