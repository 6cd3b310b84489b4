sgad_add_catch_test(lcmtypes_test SOURCES lcmtypes_test.cc LIBS sgad_lcmtypes)
target_compile_definitions(lcmtypes_test PRIVATE SGAD_LCM_STRUCT_COUNT=${SGAD_LCM_STRUCT_COUNT})
target_include_directories(lcmtypes_test PRIVATE ${PROJECT_SOURCE_DIR})
