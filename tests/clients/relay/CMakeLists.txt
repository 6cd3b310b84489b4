# The relay in-process over memq://: forwarding, the seeded loss rate, echo suppression,
# delay. The process itself is used by the loss and delay tests in network namespaces.
sgad_add_catch_test(relay_test SOURCES relay_test.cc LIBS sgad_relay)
# Two sides on one port would hear each other under LCM 1.3: refused before anything opens.
add_test(NAME "relay: two URLs on one port are refused"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/../expect_failure.sh "share port 7801"
                 ${PROJECT_BINARY_DIR}/bin/sgad-relay --url udpm://239.255.78.1:7801?ttl=0
                 --url udpm://239.255.78.2:7801?ttl=0)
set_tests_properties("relay: two URLs on one port are refused" PROPERTIES LABELS unit)
