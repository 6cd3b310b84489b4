# Test suite. Tests mirror the sources: <dir>/foo.cc is tested by tests/<dir>/foo_test.cc.
# One label per test: "unit" (in-process), "slow" (in-process, trains a model first: tens
# of seconds), "netns" (several processes over udpm in private network namespaces).

add_library(sgad_catch_main STATIC catch_main.cc)
target_link_libraries(sgad_catch_main PUBLIC Catch2::Catch2)

# sgad_add_catch_test(<name> SOURCES <files...> LIBS <targets...> [LABELS <label>])
# Builds one Catch2 executable and registers each of its test cases with CTest.
function(sgad_add_catch_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  target_link_libraries(${name} PRIVATE sgad_catch_main ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE
    SGAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SGAD_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  # One label: catch_discover_tests' script cannot pass a list through.
  list(LENGTH ARG_LABELS _n)
  if(NOT _n EQUAL 1)
    message(FATAL_ERROR "sgad_add_catch_test(${name}): give exactly one label")
  endif()
  catch_discover_tests(${name} TEST_PREFIX "${name}: " PROPERTIES LABELS ${ARG_LABELS})
endfunction()

add_subdirectory(lcmtypes)
add_subdirectory(common)
add_subdirectory(support)
add_subdirectory(integration)
add_subdirectory(clients)
add_subdirectory(model)
add_subdirectory(training)
add_subdirectory(service)
add_subdirectory(simulator)
add_subdirectory(logger)
