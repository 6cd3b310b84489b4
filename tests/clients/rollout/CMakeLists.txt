sgad_add_catch_test(rollout_test SOURCES rollout_test.cc child_process_test.cc LIBS sgad_rollout sgad_json)
