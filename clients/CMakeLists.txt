# Executables: thin mains over the component libraries, one folder each; all land in build/bin/.
file(GLOB _client_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_dir ${_client_dirs})
  get_filename_component(_name ${_dir} NAME)
  if(EXISTS ${_dir}/CMakeLists.txt AND NOT _name IN_LIST SGAD_SKIP_COMPONENTS)
    add_subdirectory(${_dir})
  endif()
endforeach()
