sgad_add_catch_test(stats_test SOURCES stats_test.cc LIBS sgad_stats)
