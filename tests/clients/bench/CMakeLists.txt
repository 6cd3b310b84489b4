# Tests of the benchmark library (clients/bench/).
sgad_add_catch_test(sgad_bench_policy_bench_test SOURCES policy_bench_test.cc LIBS sgad_bench sgad_model sgad_json)
sgad_add_catch_test(sgad_bench_auth_bench_test SOURCES auth_bench_test.cc LIBS sgad_bench sgad_transport)
