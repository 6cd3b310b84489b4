# Generates the sgad LCM message types at build time.
#   sgad_lcmtypes      INTERFACE target: C++ headers (lcm-gen --cpp-std=c++11), as system headers
#   sgad_lcmtypes_jar  sgad_lcmtypes.jar for lcm-spy, when javac is present
file(GLOB SGAD_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(_gen_dir ${CMAKE_CURRENT_BINARY_DIR}/include)

set(_headers)
set(_struct_count 0)
foreach(_lcm ${SGAD_LCM_FILES})
  get_filename_component(_name ${_lcm} NAME_WE)
  list(APPEND _headers ${_gen_dir}/sgad/${_name}.hpp)
  file(STRINGS ${_lcm} _structs REGEX "^[ \t]*struct[ \t]+")
  list(LENGTH _structs _n)
  math(EXPR _struct_count "${_struct_count} + ${_n}")
endforeach()
# Number of message structs; sgad-spy --check compares lcm-spy's discovery against it.
set(SGAD_LCM_STRUCT_COUNT ${_struct_count} CACHE INTERNAL "Number of sgad LCM structs")

add_custom_command(
  OUTPUT ${_headers}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen_dir}
  COMMAND ${LCM_GEN_EXECUTABLE} --cpp --cpp-std=c++11 --cpp-hpath ${_gen_dir} ${SGAD_LCM_FILES}
  DEPENDS ${SGAD_LCM_FILES}
  COMMENT "lcm-gen: C++ headers for ${_struct_count} sgad message types"
  VERBATIM)
# The wire schema of every struct (field kinds, array lengths, caps from "// cap: N"
# comments) that common/transport checks received bytes against before decoding, and the
# check that a message to send holds as many entries in each array as its length fields say.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(_schema ${_gen_dir}/sgad/wire_schema.inc)
set(_sizes ${_gen_dir}/sgad/wire_sizes.inc)
add_custom_command(
  OUTPUT ${_schema} ${_sizes}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen_dir}/sgad
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/cmake/gen_wire_schema.py ${_schema} ${_sizes} ${SGAD_LCM_FILES}
  DEPENDS ${SGAD_LCM_FILES} ${PROJECT_SOURCE_DIR}/cmake/gen_wire_schema.py
  COMMENT "wire schema of ${_struct_count} sgad message types"
  VERBATIM)
add_custom_target(sgad_lcmtypes_cpp DEPENDS ${_headers} ${_schema} ${_sizes})

add_library(sgad_lcmtypes INTERFACE)
add_dependencies(sgad_lcmtypes sgad_lcmtypes_cpp)
target_include_directories(sgad_lcmtypes SYSTEM INTERFACE ${_gen_dir})
target_link_libraries(sgad_lcmtypes INTERFACE lcm::lcm)

if(Java_JAVAC_EXECUTABLE AND Java_JAR_EXECUTABLE AND LCM_JAR)
  set(_java_dir ${CMAKE_CURRENT_BINARY_DIR}/java)
  set(SGAD_LCMTYPES_JAR ${PROJECT_BINARY_DIR}/share/java/sgad_lcmtypes.jar
      CACHE INTERNAL "Java jar of the sgad LCM types")
  add_custom_command(
    OUTPUT ${SGAD_LCMTYPES_JAR}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${_java_dir}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_java_dir}/src ${_java_dir}/classes
    COMMAND ${LCM_GEN_EXECUTABLE} -j --jpath ${_java_dir}/src ${SGAD_LCM_FILES}
    COMMAND ${CMAKE_COMMAND} -DSRC=${_java_dir}/src -DOUT=${_java_dir}/sources.txt
            -P ${PROJECT_SOURCE_DIR}/cmake/ListJavaSources.cmake
    COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -source 8 -target 8 -Xlint:-options
            -cp ${LCM_JAR} -d ${_java_dir}/classes @${_java_dir}/sources.txt
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/share/java
    COMMAND ${Java_JAR_EXECUTABLE} cf ${SGAD_LCMTYPES_JAR} -C ${_java_dir}/classes .
    DEPENDS ${SGAD_LCM_FILES} ${PROJECT_SOURCE_DIR}/cmake/ListJavaSources.cmake
    COMMENT "lcm-gen -j: sgad_lcmtypes.jar for lcm-spy"
    VERBATIM)
  add_custom_target(sgad_lcmtypes_jar ALL DEPENDS ${SGAD_LCMTYPES_JAR})
else()
  message(STATUS "javac or lcm.jar not found: the lcm-spy types jar is not built")
endif()
