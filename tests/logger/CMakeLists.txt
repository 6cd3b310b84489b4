sgad_add_catch_test(logger_test SOURCES episode_log_test.cc logger_node_test.cc
                    LIBS sgad_logger sgad_lcmtypes sgad_json)
# Mounts a small tmpfs, so it needs root: labelled with the other root-only tests.
sgad_add_catch_test(logger_disk_full_test SOURCES disk_full_test.cc
                    LIBS sgad_logger sgad_robomimic sgad_lcmtypes LABELS netns)
