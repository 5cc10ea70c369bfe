add_executable(affordflow
  cli/main.cpp
  cli/cmd_graph.cpp
  cli/cmd_learn.cpp
  cli/cmd_nodes.cpp
  cli/cmd_run.cpp
  cli/supervisor.cpp
  cli/cmd_sim.cpp
  cli/cmd_features.cpp
  cli/cmd_topics.cpp
  cli/cmd_incorporate.cpp
  cli/cmd_bag.cpp
  cli/cmd_record.cpp
  cli/cmd_replay.cpp
)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
target_include_directories(affordflow PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(affordflow PRIVATE affordflow::engine affordflow::all_nodes
                                         affordflow_learning_algorithms CLI11::CLI11
                                         nlohmann_json::nlohmann_json spdlog::spdlog
                                         affordflow::sim ${OpenCV_LIBS} affordflow_features_algorithms
                                         affordflow_warnings)
target_compile_definitions(affordflow PRIVATE AFFORDFLOW_VERSION="${PROJECT_VERSION}")
target_link_libraries(affordflow PRIVATE affordflow_mcap_codecs affordflow_dds)
install(TARGETS affordflow RUNTIME DESTINATION bin)
# The sub-commands share heavy headers (CLI11, nlohmann/json, Fast DDS through the DDS area):
# compiled as one unit they parse them once instead of thirteen times.
set_target_properties(affordflow PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
