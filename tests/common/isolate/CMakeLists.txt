sgad_add_catch_test(isolate_test SOURCES isolate_test.cc LIBS sgad_isolate)
