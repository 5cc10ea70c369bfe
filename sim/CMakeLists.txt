# The simulator: tool library, grasps, ODE world and actions, depth camera (affordflow::sim, over
# the plain data types only), and its node types (affordflow::sim_nodes).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(assimp REQUIRED)
find_package(embree 3 REQUIRED)

# Tool models and tool files (meshes through assimp, clouds through the io readers): no physics,
# so the tool-file fuzz target builds without the rest.
add_library(affordflow_sim_tools STATIC
  src/tool_files.cpp
  src/tool_model.cpp
)
target_include_directories(affordflow_sim_tools PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(affordflow_sim_tools
  PUBLIC affordflow::types
  PRIVATE assimp::assimp affordflow::io_algorithms affordflow_warnings)

add_library(affordflow_sim STATIC
  src/camera.cpp
  src/grasp.cpp
  src/table_scene.cpp
  src/world.cpp
)
target_include_directories(affordflow_sim PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(affordflow_sim
  PUBLIC affordflow::types affordflow_sim_tools
  PRIVATE PkgConfig::ODE assimp::assimp embree affordflow::io_algorithms affordflow_warnings)

add_library(affordflow::sim ALIAS affordflow_sim)

# The simulator's node types: tool-pose sweeps, actions, camera views, ground truth.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
affordflow_node_library(affordflow_sim_nodes nodes/sim_nodes.cpp nodes/incorporation_accuracy.cpp
                        nodes/tool_canonical_cloud.cpp nodes/recognition_nodes.cpp
                        nodes/recognition_training.cpp nodes/prediction_report.cpp
                        nodes/tool_loading.cpp
                        nodes/table_scene_nodes.cpp nodes/table_picture.cpp)
target_include_directories(affordflow_sim_nodes PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/nodes>)
target_include_directories(affordflow_sim_nodes SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(affordflow_sim_nodes
  PUBLIC affordflow::sim affordflow::perception_algorithms
  PRIVATE ${OpenCV_LIBS} nlohmann_json::nlohmann_json spdlog::spdlog)
if(TARGET affordflow_learning_algorithms)
  # The dataset assembly node and the simulator's action executor need the learning area.
  target_sources(affordflow_sim_nodes PRIVATE nodes/sim_learning_nodes.cpp)
  target_link_libraries(affordflow_sim_nodes PUBLIC affordflow::learning_algorithms)
endif()
if(TARGET affordflow_learning_algorithms AND TARGET affordflow_scene_algorithms)
  # The table-cleaning behaviour needs the saved models (learning) and the scene map (scene).
  target_sources(affordflow_sim_nodes PRIVATE nodes/table_cleaning.cpp
                                              nodes/table_cleaning_nodes.cpp nodes/table_markers.cpp)
  target_link_libraries(affordflow_sim_nodes PUBLIC affordflow::scene_algorithms
                                             affordflow::features_algorithms)
endif()
