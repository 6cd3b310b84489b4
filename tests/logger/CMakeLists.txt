sgad_add_catch_test(logger_test SOURCES episode_log_test.cc logger_node_test.cc
                    LIBS sgad_logger sgad_lcmtypes sgad_json)
