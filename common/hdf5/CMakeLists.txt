# sgad_hdf5: RAII handles over the HDF5 C API with typed attributes and datasets; errors
# are exceptions naming the file and object, and HDF5's error stack is never printed.
add_library(sgad_hdf5 hdf5.cc)
target_include_directories(sgad_hdf5 PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_hdf5 PUBLIC HDF5::HDF5 sgad_check)
