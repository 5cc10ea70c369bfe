cmake_minimum_required(VERSION 3.25)
project(affordflow VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AFFORDFLOW_BUILD_TESTS "Build the unit and integration tests" ON)
option(AFFORDFLOW_BUILD_BENCH "Build the Google Benchmark executables (tools/bench)" ON)
option(AFFORDFLOW_BUILD_FUZZ "Fuzz-only configuration: the engine and its libFuzzer targets (clang)" OFF)
option(AFFORDFLOW_WERROR "Treat warnings as errors" OFF)
option(AFFORDFLOW_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# Warnings for the project's own targets (not for third-party headers, which are SYSTEM).
add_library(affordflow_warnings INTERFACE)
target_compile_options(affordflow_warnings INTERFACE -Wall -Wextra -Wshadow -Wnon-virtual-dtor
                                                     -Wpedantic)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 reports -Wrestrict inside libstdc++'s std::string concatenation (GCC bug 105329),
  # a false positive in code that is not ours.
  target_compile_options(affordflow_warnings INTERFACE -Wno-restrict)
endif()
if(AFFORDFLOW_WERROR)
  target_compile_options(affordflow_warnings INTERFACE -Werror)
endif()
if(AFFORDFLOW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)

if(AFFORDFLOW_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "AFFORDFLOW_BUILD_FUZZ needs clang (CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  add_subdirectory(engine)
  add_subdirectory(tests/fuzz)
  return()
endif()

find_package(CLI11 REQUIRED)
# Debian's VTK (pulled in by PCL's io targets) references MPI::MPI_C without finding it.
find_package(MPI QUIET COMPONENTS C)
find_package(PCL 1.13 REQUIRED COMPONENTS common io)

add_subdirectory(engine)
add_subdirectory(nodes)
if(EXISTS ${PROJECT_SOURCE_DIR}/sim/CMakeLists.txt)
  add_subdirectory(sim)
endif()
add_subdirectory(tools)

if(AFFORDFLOW_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(AFFORDFLOW_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(tools/bench)
endif()

install(DIRECTORY graphs/ DESTINATION share/affordflow/graphs)
install(FILES schemas/graph.schema.json DESTINATION share/affordflow/schemas)
