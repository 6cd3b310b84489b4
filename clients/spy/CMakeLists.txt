# sgad-spy: the lcm-spy launcher (a configured shell script) and its headless checker.
find_file(JCHART2D_JAR jchart2d.jar PATHS /usr/share/java)
if(NOT TARGET sgad_lcmtypes_jar OR NOT Java_JAVA_EXECUTABLE)
  message(STATUS "sgad-spy is not built: it needs javac, jar and lcm.jar")
  return()
endif()

set(_classes ${CMAKE_CURRENT_BINARY_DIR}/classes)
set(SGAD_SPY_CHECK_JAR ${PROJECT_BINARY_DIR}/share/java/sgad_spy_check.jar)
add_custom_command(
  OUTPUT ${SGAD_SPY_CHECK_JAR}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_classes}
  COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -cp ${LCM_JAR} -d ${_classes}
          ${CMAKE_CURRENT_SOURCE_DIR}/SpyCheck.java
  COMMAND ${Java_JAR_EXECUTABLE} cf ${SGAD_SPY_CHECK_JAR} -C ${_classes} .
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/SpyCheck.java
  COMMENT "javac: sgad_spy_check.jar"
  VERBATIM)
add_custom_target(sgad_spy_check_jar ALL DEPENDS ${SGAD_SPY_CHECK_JAR})

configure_file(sgad-spy.in ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/sgad-spy @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ
                                GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
sgad_register_executable(sgad-spy)
