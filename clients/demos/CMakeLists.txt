# sgad-demos: scripted-expert demonstrations -> robomimic HDF5 (a thin main over sgad_simulator).
sgad_add_executable(sgad-demos main.cc)
target_link_libraries(sgad-demos PRIVATE sgad_simulator sgad_config CLI11::CLI11)
