# The sgad-train executable, end to end.
sgad_add_catch_test(sgad_train_test SOURCES sgad_train_test.cc LIBS sgad_training sgad_model sgad_robomimic)
add_dependencies(sgad_train_test sgad-train)
