# The simulator: tool library, grasps, ODE world and actions, depth camera; its nodes join the
# whole-archive node library.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(assimp REQUIRED)
find_package(embree 3 REQUIRED)

add_library(affordflow_sim STATIC
  src/camera.cpp
  src/grasp.cpp
  src/tool_files.cpp
  src/tool_model.cpp
  src/world.cpp
)
add_library(affordflow::sim ALIAS affordflow_sim)
target_include_directories(affordflow_sim PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(affordflow_sim
  PUBLIC affordflow::types
  PRIVATE PkgConfig::ODE assimp::assimp embree affordflow_io_algorithms affordflow_warnings)

# Node adapters join the whole-archive node library.
target_sources(affordflow_nodes PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/nodes/sim_nodes.cpp
                                        ${CMAKE_CURRENT_SOURCE_DIR}/nodes/incorporation_accuracy.cpp
                                        ${CMAKE_CURRENT_SOURCE_DIR}/nodes/tool_canonical_cloud.cpp)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
target_include_directories(affordflow_nodes PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/nodes>)
target_include_directories(affordflow_nodes SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(affordflow_nodes PRIVATE ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
target_link_libraries(affordflow_nodes PUBLIC affordflow_sim)
if(TARGET affordflow_learning_algorithms)
  # The dataset assembly node and the simulator's action executor need the learning area.
  target_sources(affordflow_nodes PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/nodes/sim_learning_nodes.cpp)
endif()
