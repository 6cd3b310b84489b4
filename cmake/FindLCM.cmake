# FindLCM: locates LCM 1.3.1 as Debian bookworm ships it (no CMake config).
#
# Defines the imported target lcm::lcm and these variables:
#   LCM_FOUND, LCM_INCLUDE_DIR, LCM_LIBRARY, LCM_GEN_EXECUTABLE, LCM_JAR, LCM_VERSION
# pkg-config's lcm.pc requires glib's .pc files, so it is not used: headers and the
# library are located directly.

find_path(LCM_INCLUDE_DIR lcm/lcm-cpp.hpp)
find_library(LCM_LIBRARY NAMES lcm)
find_program(LCM_GEN_EXECUTABLE lcm-gen)
find_file(LCM_JAR lcm.jar PATHS /usr/share/java /usr/local/share/java)

if(LCM_GEN_EXECUTABLE)
  execute_process(COMMAND ${LCM_GEN_EXECUTABLE} --version
                  OUTPUT_VARIABLE _lcm_gen_version ERROR_QUIET
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  string(REGEX MATCH "[0-9]+\\.[0-9]+\\.[0-9]+" LCM_VERSION "${_lcm_gen_version}")
endif()

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(LCM
  REQUIRED_VARS LCM_LIBRARY LCM_INCLUDE_DIR LCM_GEN_EXECUTABLE
  VERSION_VAR LCM_VERSION)

if(LCM_FOUND AND NOT TARGET lcm::lcm)
  add_library(lcm::lcm UNKNOWN IMPORTED)
  set_target_properties(lcm::lcm PROPERTIES
    IMPORTED_LOCATION "${LCM_LIBRARY}"
    INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${LCM_INCLUDE_DIR}")
endif()
mark_as_advanced(LCM_INCLUDE_DIR LCM_LIBRARY LCM_GEN_EXECUTABLE LCM_JAR)
