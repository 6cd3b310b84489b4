sgad_add_catch_test(sgad_hdf5_test SOURCES hdf5_test.cc LIBS sgad_hdf5)
