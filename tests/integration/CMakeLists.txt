# Multi-process tests over udpm, each inside private network namespaces it creates.
sgad_add_catch_test(udpm_netns_test SOURCES udpm_netns_test.cc
                    LIBS sgad_test_support LABELS netns)
add_dependencies(udpm_netns_test sgad-ping transport_test)

sgad_add_catch_test(pipeline_netns_test SOURCES pipeline_netns_test.cc
                    LIBS sgad_test_support sgad_policy sgad_robomimic sgad_lcmtypes LABELS netns)
add_dependencies(pipeline_netns_test sgad-policy sgad-sim sgad-logger)
