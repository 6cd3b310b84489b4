# sgad_robomimic: robomimic-format HDF5 datasets and logs (writer and reader).
add_library(sgad_robomimic robomimic.cc)
target_include_directories(sgad_robomimic PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_robomimic PUBLIC Eigen3::Eigen PRIVATE sgad_hdf5 sgad_check fmt::fmt)
