# Plain data types shared by algorithms and nodes (no engine dependency).
add_library(affordflow_types INTERFACE)
add_library(affordflow::types ALIAS affordflow_types)
target_include_directories(affordflow_types INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/types/include>)
target_link_libraries(affordflow_types INTERFACE Eigen3::Eigen)

add_library(affordflow_engine STATIC
  src/diagnostics.cpp
  src/graph_export.cpp
  src/loader.cpp
  src/loader_contracts.cpp
  src/loader_edges.cpp
  src/loader_includes.cpp
  src/loader_interface.cpp
  src/loader_nodes.cpp
  src/loader_yaml.cpp
  src/node.cpp
  src/params.cpp
  src/port_types.cpp
  src/registry.cpp
  src/scheduler.cpp
  src/stop_signal.cpp
  src/testing.cpp
  src/write_paths.cpp
)
add_library(affordflow::engine ALIAS affordflow_engine)
target_include_directories(affordflow_engine PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(affordflow_engine
  PUBLIC affordflow::types Threads::Threads
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json spdlog::spdlog affordflow_warnings)
