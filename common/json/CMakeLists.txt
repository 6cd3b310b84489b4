# sgad_json: JSON lines through nlohmann-json (header only).
find_package(nlohmann_json 3 REQUIRED)
add_library(sgad_json INTERFACE)
target_include_directories(sgad_json INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(sgad_json INTERFACE sgad_check nlohmann_json::nlohmann_json)
