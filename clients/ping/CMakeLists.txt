sgad_add_executable(sgad-ping main.cc)
target_link_libraries(sgad-ping PRIVATE sgad_transport sgad_config CLI11::CLI11 fmt::fmt)
