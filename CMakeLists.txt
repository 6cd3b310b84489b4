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

# ccache, when installed, makes rebuilds across clones and build trees cheap.
find_program(SGAD_CCACHE ccache)
if(SGAD_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${SGAD_CCACHE})
  set(CMAKE_C_COMPILER_LAUNCHER ${SGAD_CCACHE})
endif()

option(SGAD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SGAD_BUILD_TESTS "Build the test suite" ON)
option(SGAD_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; ASan+UBSan)" OFF)

add_compile_options(-Wall -Wextra)
# Eigen's heap allocations on 64-byte boundaries (a cache line, one AVX-512 vector): built
# without -m flags, Eigen aligns them to 16 bytes only, so the weights the SIMD kernels
# stream sat at whatever offset the heap gave, and a batch of 16 took 1.10 ms or 1.16-1.44 ms
# from one process to the next (`sgad-bench policy --batch 1 16`). Fixed-size objects keep
# their 16-byte alignment (no struct layout changes). Arithmetic does not depend on it.
add_compile_definitions(EIGEN_MAX_ALIGN_BYTES=64 EIGEN_MAX_STATIC_ALIGN_BYTES=16)
if(SGAD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SGAD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SGAD_FUZZ needs clang (CXX=clang++ CC=clang); found ${CMAKE_CXX_COMPILER_ID}")
  endif()
  # Every library is instrumented for coverage and the sanitizers; only the fuzz targets
  # link libFuzzer's main (tests/fuzz).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- Dependencies (Debian bookworm packages; scripts/install_deps.sh) --------------
find_package(LCM 1.3 REQUIRED)
find_package(Sodium 1.0.18 REQUIRED)  # libsodium-dev: authenticated LCM messages
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(mujoco 2.2 REQUIRED)
# Debian's libmujoco-dev 2.2.2 lists /usr/include/libqhull_r/ (not shipped) among the
# imported target's include directories, which CMake rejects; keep only existing ones.
get_target_property(_mujoco_includes mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
set(_mujoco_existing_includes)
foreach(_dir IN LISTS _mujoco_includes)
  if(EXISTS ${_dir})
    list(APPEND _mujoco_existing_includes ${_dir})
  endif()
endforeach()
set_target_properties(mujoco::mujoco PROPERTIES
                      INTERFACE_INCLUDE_DIRECTORIES "${_mujoco_existing_includes}")

find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
find_package(Java COMPONENTS Development)

# ---- Components --------------------------------------------------------------------
add_subdirectory(lcmtypes)
add_subdirectory(common)
add_subdirectory(model)
add_subdirectory(training)
add_subdirectory(service)
add_subdirectory(simulator)
add_subdirectory(logger)
add_subdirectory(clients)

if(SGAD_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
  include(CTest)
  include(Catch)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SGAD_FUZZ)
  add_subdirectory(tests/fuzz ${PROJECT_BINARY_DIR}/tests_fuzz)
endif()
