# libFuzzer targets (SGAD_FUZZ=ON, clang): validation+decode of every message type, the
# config loader, the checkpoint and dataset readers, the policy server's Submit path, and the
# direct udpm receiver's datagram parser.
# Built with -fsanitize=fuzzer,address,undefined; scripts/fuzz.sh runs each for a bounded
# time on its seed corpus (tests/fuzz/corpus/<target>/).
set(SGAD_FUZZ_TARGETS)
function(sgad_add_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cc)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set(SGAD_FUZZ_TARGETS ${SGAD_FUZZ_TARGETS} ${name} PARENT_SCOPE)
endfunction()

sgad_add_fuzz_target(fuzz_messages LIBS sgad_transport sgad_messages sgad_lcmtypes sgad_check)
sgad_add_fuzz_target(fuzz_config LIBS sgad_config sgad_model sgad_server yaml-cpp)
sgad_add_fuzz_target(fuzz_checkpoint LIBS sgad_model)
sgad_add_fuzz_target(fuzz_dataset LIBS sgad_robomimic sgad_training)
sgad_add_fuzz_target(fuzz_submit LIBS sgad_server sgad_training sgad_model)
sgad_add_fuzz_target(fuzz_udpm LIBS sgad_transport sgad_check)
add_custom_target(sgad_fuzz_targets DEPENDS ${SGAD_FUZZ_TARGETS})
