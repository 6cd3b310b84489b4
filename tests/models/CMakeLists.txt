# Tests of the trained models committed in models/ against their configs and tasks.
sgad_add_catch_test(sgad_models_test SOURCES committed_models_test.cc
                    LIBS sgad_model sgad_simulator sgad_config)
