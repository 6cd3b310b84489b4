# sgad-top: its tables, views and receiver in-process (memq://, a pseudo-terminal), and
# the program itself in a pseudo-terminal against a live session in a network namespace.
sgad_add_catch_test(top_test
                    SOURCES top_model_test.cc top_view_test.cc top_monitor_test.cc terminal_test.cc
                    LIBS sgad_top sgad_messages sgad_lcmtypes sgad_json util)

sgad_add_catch_test(top_netns_test SOURCES top_netns_test.cc
                    LIBS sgad_test_support sgad_json util LABELS netns)
add_dependencies(top_netns_test sgad-top sgad-policy sgad-sim)
