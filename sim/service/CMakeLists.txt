# The simulator as a DDS service (`affordflow sim serve`) and its client, the "dds" executor of
# sim_action_trials and the "sim_dds" action executor of the learning nodes: the one part that
# knows both the simulator and the DDS transport, so that sim, dds and mcap stay peers.
add_library(affordflow_sim_service STATIC src/server.cpp src/serve.cpp src/client.cpp)
add_library(affordflow::sim_service ALIAS affordflow_sim_service)
target_include_directories(affordflow_sim_service PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(affordflow_sim_service
  PUBLIC affordflow::sim affordflow::engine
  PRIVATE affordflow::dds spdlog::spdlog affordflow_warnings)

affordflow_node_library(affordflow_sim_service_nodes nodes/remote_executor.cpp)
target_link_libraries(affordflow_sim_service_nodes PUBLIC affordflow::sim_service)
if(TARGET affordflow_learning_algorithms)
  # Action selection on the servers: the learning nodes' executor "sim_dds".
  target_sources(affordflow_sim_service_nodes PRIVATE nodes/action_executor.cpp)
  target_link_libraries(affordflow_sim_service_nodes PUBLIC affordflow::learning_algorithms)
endif()
