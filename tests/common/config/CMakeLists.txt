sgad_add_catch_test(config_test SOURCES config_test.cc cli_test.cc LIBS sgad_config)
