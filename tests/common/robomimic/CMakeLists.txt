# Tests of sgad_robomimic.
sgad_add_catch_test(sgad_robomimic_test SOURCES robomimic_test.cc LIBS sgad_robomimic)
