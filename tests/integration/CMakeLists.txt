# Multi-process tests over udpm, each inside private network namespaces it creates.
sgad_add_catch_test(udpm_netns_test SOURCES udpm_netns_test.cc
                    LIBS sgad_test_support LABELS netns)
add_dependencies(udpm_netns_test sgad-ping transport_test)

sgad_add_catch_test(pipeline_netns_test SOURCES pipeline_netns_test.cc
                    LIBS sgad_test_support sgad_robomimic sgad_lcmtypes LABELS netns)
add_dependencies(pipeline_netns_test sgad-policy sgad-sim sgad-logger)

sgad_add_catch_test(rollout_netns_test SOURCES rollout_netns_test.cc
                    LIBS sgad_test_support sgad_robomimic sgad_json LABELS netns)
add_dependencies(rollout_netns_test sgad-rollout sgad-policy sgad-sim sgad-logger)

sgad_add_catch_test(lan_netns_test SOURCES lan_netns_test.cc
                    LIBS sgad_test_support sgad_robomimic LABELS netns)
add_dependencies(lan_netns_test sgad-policy sgad-sim sgad-logger)

sgad_add_catch_test(bad_input_netns_test SOURCES bad_input_netns_test.cc
                    LIBS sgad_test_support LABELS netns)
add_dependencies(bad_input_netns_test sgad-policy sgad-sim sgad_test_flood)

sgad_add_catch_test(hostile_netns_test SOURCES hostile_netns_test.cc
                    LIBS sgad_test_support LABELS netns)
add_dependencies(hostile_netns_test sgad-policy sgad-sim sgad-logger sgad-rollout sgad_test_hostile)
sgad_add_catch_test(auth_netns_test SOURCES auth_netns_test.cc
                    LIBS sgad_test_support LABELS netns)
add_dependencies(auth_netns_test sgad-policy sgad-sim sgad-rollout sgad-keygen sgad_test_attack)
sgad_add_catch_test(loss_netns_test SOURCES loss_netns_test.cc
                    LIBS sgad_test_support sgad_robomimic LABELS netns)
add_dependencies(loss_netns_test sgad-policy sgad-sim sgad-logger sgad-rollout sgad-relay)
sgad_add_catch_test(delay_netns_test SOURCES delay_netns_test.cc
                    LIBS sgad_test_support sgad_robomimic sgad_json LABELS netns)
add_dependencies(delay_netns_test sgad-policy sgad-sim sgad-logger sgad-relay sgad-rollout)
