sgad_add_catch_test(transport_test SOURCES transport_test.cc LIBS sgad_transport sgad_lcmtypes)
sgad_add_catch_test(link_probe_test SOURCES link_probe_test.cc LIBS sgad_transport)
sgad_add_catch_test(event_log_test SOURCES event_log_test.cc LIBS sgad_transport lcm::lcm)
sgad_add_catch_test(auth_test SOURCES auth_test.cc LIBS sgad_transport sgad_lcmtypes lcm::lcm)
