# sgad_add_executable(<name> <sources...>)
#   Adds an executable (landing in build/bin/) and registers it for the command-line tests
#   every executable must pass (it answers --help).
# sgad_register_executable(<name>)
#   Registers an executable made another way (e.g. a configured launcher script).
function(sgad_add_executable name)
  add_executable(${name} ${ARGN})
  sgad_register_executable(${name})
endfunction()

function(sgad_register_executable name)
  set_property(GLOBAL APPEND PROPERTY SGAD_EXECUTABLES ${name})
endfunction()
