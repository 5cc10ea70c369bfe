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
option(AFFORDFLOW_BUILD_FUZZ "Fuzz configuration: every library instrumented, the libFuzzer targets (clang)" OFF)
option(AFFORDFLOW_WERROR "Treat warnings as errors" OFF)
option(AFFORDFLOW_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(AFFORDFLOW_TSAN "Build with ThreadSanitizer" OFF)
option(AFFORDFLOW_BUILD_PYTHON "Build the Python module (pybind11; python/)" ON)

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
if(AFFORDFLOW_TSAN)
  if(AFFORDFLOW_SANITIZE)
    message(FATAL_ERROR "AFFORDFLOW_TSAN and AFFORDFLOW_SANITIZE cannot be combined")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

if(AFFORDFLOW_BUILD_PYTHON)
  # The module links the static libraries: every object is position-independent then (the same
  # code otherwise; Debian's GCC builds position-independent executables anyway).
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  # The system Python (Debian's, whose numpy and pytest the install script installs), not the
  # first python3 on PATH, unless the user names one.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  # Development.Embed: tools/bench/bench_python embeds the interpreter.
  find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module Development.Embed)
  # Here, not in python/: its imported targets are seen by the directories below this one only.
  find_package(pybind11 2.10 CONFIG REQUIRED)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)

if(AFFORDFLOW_BUILD_FUZZ)
  # Every library instrumented for libFuzzer; the targets (tests/fuzz) link the fuzzer's main.
  # Build them with `--target fuzz_targets`, which builds only the libraries they need.
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "AFFORDFLOW_BUILD_FUZZ needs clang (CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(CLI11 REQUIRED)
# Debian's VTK (pulled in by PCL's io targets) references MPI::MPI_C without finding it.
find_package(MPI QUIET COMPONENTS C)
find_package(PCL 1.13 REQUIRED COMPONENTS common io)

# Build areas: engine <- nodes (core, io, perception; features, learning, scene) <- {sim, dds,
# mcap} <- tools. Every area but the engine and the core node library can be left out with
# AFFORDFLOW_SKIP_AREAS (a list: features;learning;scene;sim;dds;mcap); what needs a skipped area is
# left out with it, and `affordflow_area(NAME)` tells whether an area is built.
set(AFFORDFLOW_AREAS features learning scene sim dds mcap)
foreach(area ${AFFORDFLOW_SKIP_AREAS})
  if(NOT area IN_LIST AFFORDFLOW_AREAS)
    message(FATAL_ERROR "AFFORDFLOW_SKIP_AREAS: unknown area '${area}' (areas: ${AFFORDFLOW_AREAS})")
  endif()
endforeach()
function(affordflow_area area out)
  if(area IN_LIST AFFORDFLOW_SKIP_AREAS)
    set(${out} OFF PARENT_SCOPE)
  else()
    set(${out} ON PARENT_SCOPE)
  endif()
endfunction()

# Each area's node adapters form one library, registered here; they register their node types
# from static initialisers that nothing references by name, so affordflow::all_nodes links them
# whole (the linker would drop the registrations otherwise). A node library links algorithm
# libraries, never another node library (a library linked both whole and plain is an error).
function(affordflow_node_library name)
  add_library(${name} STATIC ${ARGN})
  string(REPLACE "affordflow_" "" short ${name})
  add_library(affordflow::${short} ALIAS ${name})
  target_link_libraries(${name} PUBLIC affordflow::engine PRIVATE affordflow_warnings)
  set_property(GLOBAL APPEND PROPERTY AFFORDFLOW_NODE_LIBRARIES ${name})
endfunction()

add_subdirectory(engine)
add_subdirectory(nodes)
affordflow_area(sim AFFORDFLOW_WITH_SIM)
affordflow_area(dds AFFORDFLOW_WITH_DDS)
affordflow_area(mcap AFFORDFLOW_WITH_MCAP)
if(AFFORDFLOW_WITH_SIM)
  add_subdirectory(sim)
endif()
if(AFFORDFLOW_WITH_DDS)
  add_subdirectory(dds)
endif()
if(AFFORDFLOW_WITH_MCAP)
  add_subdirectory(mcap)
endif()
if(AFFORDFLOW_WITH_SIM AND AFFORDFLOW_WITH_DDS)
  add_subdirectory(sim/service)  # the simulator over DDS: the one part that knows both
endif()

add_library(affordflow_all_nodes INTERFACE)
add_library(affordflow::all_nodes ALIAS affordflow_all_nodes)
get_property(node_libraries GLOBAL PROPERTY AFFORDFLOW_NODE_LIBRARIES)
foreach(lib ${node_libraries})
  target_link_libraries(affordflow_all_nodes INTERFACE "$<LINK_LIBRARY:WHOLE_ARCHIVE,${lib}>")
endforeach()

add_subdirectory(tools)

if(AFFORDFLOW_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(AFFORDFLOW_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(AFFORDFLOW_BUILD_PYTHON)
  add_subdirectory(python)  # after enable_testing(): its pytest suite is a test
endif()
if(AFFORDFLOW_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(tools/bench)
endif()

install(DIRECTORY graphs/ DESTINATION share/affordflow/graphs)
install(FILES schemas/graph.schema.json DESTINATION share/affordflow/schemas)
