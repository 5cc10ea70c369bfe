# Scene perception: the table-top scene as an OctoMap occupancy tree fused from depth frames,
# and the objects in it.
find_package(octomap REQUIRED)

# Algorithms: plain C++ over Eigen and liboctomap; no engine headers. Included as
# "scene/<name>.h" (the include root is nodes/).
add_library(affordflow_scene_algorithms STATIC scene_map.cpp)
target_include_directories(affordflow_scene_algorithms PUBLIC
                           $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/..>)
target_include_directories(affordflow_scene_algorithms SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(affordflow_scene_algorithms
  PUBLIC affordflow::types Eigen3::Eigen
  PRIVATE ${OCTOMAP_LIBRARIES} affordflow_warnings)

add_library(affordflow::scene_algorithms ALIAS affordflow_scene_algorithms)

affordflow_node_library(affordflow_scene_nodes scene_nodes.cpp)
target_link_libraries(affordflow_scene_nodes PUBLIC affordflow::scene_algorithms)
