cmake_minimum_required(VERSION 3.22)
project(selfgad VERSION 0.1.0 LANGUAGES C CXX)

# ---- Build settings ---------------------------------------------------------------
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(SgadExecutable)

option(SGAD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SGAD_BUILD_TESTS "Build the test suite" ON)

add_compile_options(-Wall -Wextra)
if(SGAD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- Dependencies (Debian bookworm packages; scripts/install_deps.sh) --------------
find_package(LCM 1.3 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(mujoco 2.2 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
find_package(Java COMPONENTS Development)

# ---- Components --------------------------------------------------------------------
add_subdirectory(lcmtypes)
add_subdirectory(common)
# Components under construction join the build once their folder has a CMakeLists.txt.
foreach(_component service simulator)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${_component}/CMakeLists.txt AND NOT _component IN_LIST SGAD_SKIP_COMPONENTS)
    add_subdirectory(${_component})
  endif()
endforeach()
add_subdirectory(clients)

if(SGAD_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
  include(CTest)
  include(Catch)
  enable_testing()
  add_subdirectory(tests)
endif()
