# The relay in-process over memq://: forwarding, the seeded loss rate, echo suppression,
# delay. The process itself is used by the loss and delay tests in network namespaces.
sgad_add_catch_test(relay_test SOURCES relay_test.cc LIBS sgad_relay)
