# sgad_check: SGAD_THROW_UNLESS (bad input) and SGAD_DEMAND (invariants); header only.
add_library(sgad_check INTERFACE)
target_include_directories(sgad_check INTERFACE ${PROJECT_SOURCE_DIR})
