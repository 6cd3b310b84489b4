# Command-line behaviour shared by every executable.
add_subdirectory(bench)
add_subdirectory(relay)
add_subdirectory(rollout)
add_subdirectory(top)
add_subdirectory(train)

get_property(_executables GLOBAL PROPERTY SGAD_EXECUTABLES)
foreach(_exe ${_executables})
  add_test(NAME "help: ${_exe}" COMMAND ${PROJECT_BINARY_DIR}/bin/${_exe} --help)
  set_tests_properties("help: ${_exe}" PROPERTIES LABELS unit PASS_REGULAR_EXPRESSION "Usage")
endforeach()

set(_expect ${CMAKE_CURRENT_SOURCE_DIR}/expect_failure.sh)
# expect_output.sh REGEX CMD...: CMD must succeed and print a match (a PASS_REGULAR_EXPRESSION
# alone would ignore the exit code).
set(_expect_output ${CMAKE_CURRENT_SOURCE_DIR}/expect_output.sh)
add_test(NAME "config: unknown key in a file names its path"
         COMMAND ${_expect} "key 'lcm.urll': unknown key"
                 ${PROJECT_BINARY_DIR}/bin/sgad-ping --config ${CMAKE_CURRENT_SOURCE_DIR}/unknown_key.yaml --print-config)
add_test(NAME "config: unknown key in --set names its path"
         COMMAND ${_expect} "--set lcm.bogus=1: key 'lcm.bogus': unknown key"
                 ${PROJECT_BINARY_DIR}/bin/sgad-ping --set lcm.bogus=1 --print-config)
add_test(NAME "config: print-config shows the effective config"
         COMMAND ${PROJECT_BINARY_DIR}/bin/sgad-ping --config ${PROJECT_SOURCE_DIR}/configs/lcm/lan.yaml
                 --set lcm.queue_capacity=64 --print-config)
set_tests_properties("config: print-config shows the effective config" PROPERTIES
                     PASS_REGULAR_EXPRESSION "ttl=1.*queue_capacity: 64")
set_tests_properties("config: unknown key in a file names its path"
                     "config: unknown key in --set names its path"
                     "config: print-config shows the effective config" PROPERTIES LABELS unit)

if(TARGET sgad_spy_check_jar)
  add_test(NAME "spy: lcm-spy discovers every sgad type" COMMAND ${PROJECT_BINARY_DIR}/bin/sgad-spy --check)
  set_tests_properties("spy: lcm-spy discovers every sgad type" PROPERTIES LABELS unit
    PASS_REGULAR_EXPRESSION "discovers ${SGAD_LCM_STRUCT_COUNT} sgad types \\(lcmtypes/ defines ${SGAD_LCM_STRUCT_COUNT}\\)")
  add_test(NAME "spy: without a display it says so in one line"
           COMMAND env -u DISPLAY -u WAYLAND_DISPLAY ${_expect} "lcm-spy needs a display"
                   ${PROJECT_BINARY_DIR}/bin/sgad-spy --url memq://)
  add_test(NAME "spy: a display that cannot be opened gives one line, no stack trace"
           COMMAND env DISPLAY=:97 ${_expect} "could not be opened"
                   ${PROJECT_BINARY_DIR}/bin/sgad-spy --url memq://)
  set_tests_properties("spy: without a display it says so in one line"
                       "spy: a display that cannot be opened gives one line, no stack trace"
                       PROPERTIES LABELS unit FAIL_REGULAR_EXPRESSION "at java\\.")
endif()

# sgad-rollout refuses bad sweeps before starting anything, naming what is wrong.
add_test(NAME "rollout: an unknown sampler is named with the valid ones"
         COMMAND ${_expect} "key 'samplers[0].name': 'bogus' is not one of: random"
                 ${PROJECT_BINARY_DIR}/bin/sgad-rollout --checkpoint ${CMAKE_CURRENT_SOURCE_DIR}/unknown_key.yaml --sampler bogus)
add_test(NAME "rollout: a misspelt sampler setting lists the valid keys"
         COMMAND ${_expect} "key 'samplers[0].betta': unknown key"
                 ${PROJECT_BINARY_DIR}/bin/sgad-rollout --sampler selfgad:betta=3 --print-config)
add_test(NAME "rollout: a missing checkpoint is named"
         COMMAND ${_expect} "no checkpoint file /nonexistent/strong.h5"
                 ${PROJECT_BINARY_DIR}/bin/sgad-rollout --checkpoint /nonexistent/strong.h5)
add_test(NAME "rollout: an unknown task lists the valid ones"
         COMMAND ${_expect} "unknown task 'pushy'; valid tasks: block_push, kitchen, lift, push_t, square"
                 ${PROJECT_BINARY_DIR}/bin/sgad-rollout --checkpoint ${CMAKE_CURRENT_SOURCE_DIR}/unknown_key.yaml --task pushy)
add_test(NAME "rollout: an unknown drift target lists the task's ones"
         COMMAND ${_expect} "rollout.drift_target: 'moon' is not a drift target of push_t; valid: goal, block"
                 ${PROJECT_BINARY_DIR}/bin/sgad-rollout --checkpoint ${CMAKE_CURRENT_SOURCE_DIR}/unknown_key.yaml
                 --drift 1 --set drift_target=moon)
add_test(NAME "rollout: a task without drift targets runs static sweeps"
         COMMAND ${_expect} "no checkpoint file /nonexistent/strong.h5"
                 ${PROJECT_BINARY_DIR}/bin/sgad-rollout --checkpoint /nonexistent/strong.h5 --task lift)
add_test(NAME "demos: a control the task does not take lists the ones it does"
         COMMAND ${_expect} "task 'push_t': control 'delta' is not accepted; valid controls: position"
                 ${PROJECT_BINARY_DIR}/bin/sgad-demos --task push_t --control delta --episodes 1)
add_test(NAME "rollout: a control the task does not take is named before anything starts"
         COMMAND ${_expect} "rollout.sim_overrides: task 'lift': control 'velocity' is not accepted; valid controls: delta, position"
                 ${PROJECT_BINARY_DIR}/bin/sgad-rollout --checkpoint /nonexistent/strong.h5 --task lift
                 --set "sim_overrides=[task_config.control=velocity]")
set_tests_properties("demos: a control the task does not take lists the ones it does"
                     "rollout: a control the task does not take is named before anything starts"
                     PROPERTIES LABELS unit)
set_tests_properties("rollout: an unknown sampler is named with the valid ones"
                     "rollout: an unknown drift target lists the task's ones"
                     "rollout: a task without drift targets runs static sweeps"
                     "rollout: a misspelt sampler setting lists the valid keys"
                     "rollout: a missing checkpoint is named"
                     "rollout: an unknown task lists the valid ones" PROPERTIES LABELS unit)

# The transport benchmark makes its own private network namespace (root, as in CI).
# Its first line is the machine's system-call cost, measured in the same run.
add_test(NAME "bench: lcm prints one line per client count"
         COMMAND ${_expect_output} "\"bench\":\"syscall\",\"null_syscall_us\":[0-9.]+,\"udp_send_recv_us\":[0-9.]+}\n.*\"clients\":1,.*\"overhead_p99_us\".*\n.*\"clients\":8,.*\n.*\"clients\":64,"
                 ${PROJECT_BINARY_DIR}/bin/sgad-bench lcm --json --decisions 4)
set_tests_properties("bench: lcm prints one line per client count" PROPERTIES LABELS netns)
# A lost chunk (every 7th dropped by the clients' test hook) fails the command, naming it.
add_test(NAME "bench: lcm fails on a lost chunk instead of printing a result"
         COMMAND ${_expect} "chunks lost or later than 300 ms with 8 clients"
                 ${PROJECT_BINARY_DIR}/bin/sgad-bench lcm --json --clients 8 --decisions 4
                 --test-drop-every 7 --chunk-timeout-ms 300)
set_tests_properties("bench: lcm fails on a lost chunk instead of printing a result" PROPERTIES LABELS netns
  FAIL_REGULAR_EXPRESSION "\"bench\":\"lcm\"")
# Both receive modes and both send modes are measured by default, LCM's own first; a
# chunk lost with direct receive or direct send fails the command as well.
add_test(NAME "bench: lcm measures both receive modes and both send modes"
         COMMAND ${_expect_output} "\"clients\":8,[^\n]*\"receive\":\"lcm\",\"send\":\"lcm\"[^\n]*\n[^\n]*\"clients\":8,[^\n]*\"receive\":\"lcm\",\"send\":\"direct\"[^\n]*\n[^\n]*\"clients\":8,[^\n]*\"to_client_median_us\"[^\n]*\"receive\":\"direct\",\"send\":\"lcm\"[^\n]*\n[^\n]*\"clients\":8,[^\n]*\"receive\":\"direct\",\"send\":\"direct\""
                 ${PROJECT_BINARY_DIR}/bin/sgad-bench lcm --json --clients 8 --decisions 4)
set_tests_properties("bench: lcm measures both receive modes and both send modes" PROPERTIES LABELS netns)
add_test(NAME "bench: lcm with direct send fails on a lost chunk"
         COMMAND ${_expect} "chunks lost or later than 300 ms with 8 clients"
                 ${PROJECT_BINARY_DIR}/bin/sgad-bench lcm --json --clients 8 --decisions 4 --send direct
                 --test-drop-every 7 --chunk-timeout-ms 300)
set_tests_properties("bench: lcm with direct send fails on a lost chunk" PROPERTIES LABELS netns
  FAIL_REGULAR_EXPRESSION "\"bench\":\"lcm\"")
add_test(NAME "bench: lcm with direct receive fails on a lost chunk"
         COMMAND ${_expect} "chunks lost or later than 300 ms with 8 clients"
                 ${PROJECT_BINARY_DIR}/bin/sgad-bench lcm --json --clients 8 --decisions 4 --receive direct
                 --test-drop-every 7 --chunk-timeout-ms 300)
set_tests_properties("bench: lcm with direct receive fails on a lost chunk" PROPERTIES LABELS netns
  FAIL_REGULAR_EXPRESSION "\"bench\":\"lcm\"")
# --samples writes one line per timed request (1 client, 3 rounds, four pairs of modes: 12), and an
# unwritable file fails before anything is measured.
add_test(NAME "bench: lcm --samples writes every timed request"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lcm_samples_test.sh ${PROJECT_BINARY_DIR}/bin/sgad-bench
                 ${PROJECT_SOURCE_DIR}/scripts/bench/lcm_tail.py ${CMAKE_CURRENT_BINARY_DIR}/lcm_samples.jsonl)
set_tests_properties("bench: lcm --samples writes every timed request" PROPERTIES LABELS netns)
add_test(NAME "bench: lcm --samples to an unwritable file fails first"
         COMMAND ${_expect} "cannot write --samples file"
                 ${PROJECT_BINARY_DIR}/bin/sgad-bench lcm --clients 1 --decisions 1 --samples /nonexistent/dir/s.jsonl)
set_tests_properties("bench: lcm --samples to an unwritable file fails first" PROPERTIES LABELS netns
  FAIL_REGULAR_EXPRESSION "\"bench\":\"lcm\"")
# With --chunk-url the service sends on another port, and every chunk still arrives.
add_test(NAME "bench: lcm with the chunks on another port"
         COMMAND ${_expect_output} "\"clients\":8,.*\"chunk_url\":\"udpm://239.255.76.67:7668\\?ttl=0\",\"url\":\"udpm://239.255.76.67:7667\\?ttl=0\""
                 ${PROJECT_BINARY_DIR}/bin/sgad-bench lcm --json --clients 8 --decisions 4
                 --chunk-url udpm://239.255.76.67:7668?ttl=0)
set_tests_properties("bench: lcm with the chunks on another port" PROPERTIES LABELS netns)
# The same port is refused before anything opens, naming both URLs.
add_test(NAME "bench: lcm refuses chunks on the URL's own port"
         COMMAND ${_expect} "needs a udpm:// --url on another port"
                 ${PROJECT_BINARY_DIR}/bin/sgad-bench lcm --json --clients 1 --decisions 1
                 --chunk-url udpm://239.255.76.99:7667?ttl=0)
set_tests_properties("bench: lcm refuses chunks on the URL's own port" PROPERTIES LABELS netns)
