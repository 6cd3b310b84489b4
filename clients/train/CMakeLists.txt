# sgad-train: trains a diffusion policy on a robomimic HDF5 dataset (a thin main over sgad_training).
sgad_add_executable(sgad-train main.cc)
target_link_libraries(sgad-train PRIVATE sgad_training sgad_model sgad_config CLI11::CLI11 fmt::fmt)
