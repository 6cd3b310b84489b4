# sgad_robomimic: robomimic-format HDF5 datasets and logs (writer and reader).
add_library(sgad_robomimic robomimic.cc)
target_include_directories(sgad_robomimic PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(sgad_robomimic SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(sgad_robomimic PUBLIC Eigen3::Eigen PRIVATE ${HDF5_LIBRARIES})
target_compile_definitions(sgad_robomimic PRIVATE ${HDF5_DEFINITIONS})
