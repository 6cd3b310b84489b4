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
  # --warn NoTests: a name ctest passes that matches no test case fails (a name with a
  # `;` is split by CMake; it once made ten test cases pass without running).
  catch_discover_tests(${name} TEST_PREFIX "${name}: " EXTRA_ARGS --warn NoTests
                       PROPERTIES LABELS ${ARG_LABELS})
endfunction()

# sgad_add_catch_tests(<prefix> TESTS <names...> LIBS <targets...>)
# One unit test executable <prefix><name> per <name>.cc of the calling folder, each
# linking LIBS.
function(sgad_add_catch_tests prefix)
  cmake_parse_arguments(ARG "" "" "TESTS;LIBS" ${ARGN})
  foreach(_t ${ARG_TESTS})
    sgad_add_catch_test(${prefix}${_t} SOURCES ${_t}.cc LIBS ${ARG_LIBS})
  endforeach()
endfunction()

add_subdirectory(lcmtypes)
add_subdirectory(common)
add_subdirectory(support)
add_subdirectory(integration)
add_subdirectory(clients)
add_subdirectory(model)
add_subdirectory(models)
add_subdirectory(training)
add_subdirectory(service)
add_subdirectory(simulator)
add_subdirectory(logger)

# ---- What light programs link: the logger and the rollout runner stay free of the
# simulator (and MuJoCo), the policy and its LCM node. The dependency closure of a target
# is computed here, at configure time, and a test fails if a forbidden library is in it.
function(sgad_link_closure target out_var)
  set(_seen ${${out_var}})
  foreach(_prop LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
    get_target_property(_libs ${target} ${_prop})
    if(NOT _libs)
      continue()
    endif()
    foreach(_lib IN LISTS _libs)
      string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" _lib "${_lib}")
      if(_lib IN_LIST _seen)
        continue()
      endif()
      list(APPEND _seen ${_lib})
      if(TARGET ${_lib})
        sgad_link_closure(${_lib} _seen)
      endif()
    endforeach()
  endforeach()
  set(${out_var} ${_seen} PARENT_SCOPE)
endfunction()

function(sgad_add_link_check target forbidden_regex)
  set(_closure)
  sgad_link_closure(${target} _closure)
  # Space-separated: a ';' in the property would split the regex into a broken list.
  string(REPLACE ";" " " _closure_text "${_closure}")
  add_test(NAME "links: ${target} links no ${forbidden_regex}"
           COMMAND ${CMAKE_COMMAND} -E echo "${target} links: ${_closure_text}")
  set_tests_properties("links: ${target} links no ${forbidden_regex}" PROPERTIES LABELS unit
                       FAIL_REGULAR_EXPRESSION "[: ](${forbidden_regex})( |$)")
endfunction()

sgad_add_link_check(sgad-logger "sgad_simulator|sgad_sim_lcm|mujoco::mujoco|sgad_model|sgad_policy_lcm")
sgad_add_link_check(sgad-rollout "sgad_simulator|sgad_sim_lcm|mujoco::mujoco|sgad_policy_lcm")
sgad_add_link_check(sgad-top "sgad_simulator|sgad_sim_lcm|mujoco::mujoco|sgad_model|sgad_policy_lcm")
add_test(NAME "links: no logger/ file includes a simulator/ header"
         COMMAND grep -rn "include \"simulator/" ${PROJECT_SOURCE_DIR}/logger)
set_tests_properties("links: no logger/ file includes a simulator/ header" PROPERTIES LABELS unit
                     WILL_FAIL TRUE)

# The paper scripts' own logic (standard-library Python).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME "scripts: paper.py gives each result row its plot series"
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/paper/paper_test.py)
  set_tests_properties("scripts: paper.py gives each result row its plot series" PROPERTIES LABELS unit)
endif()
