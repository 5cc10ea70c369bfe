# Algorithm libraries: plain C++ over Eigen/PCL/OpenCV, no engine headers.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
add_library(affordflow_io_algorithms STATIC
  io/cloud_io.cpp
  io/image_io.cpp
  io/table_io.cpp
)
target_include_directories(affordflow_io_algorithms PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_include_directories(affordflow_io_algorithms SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(affordflow_io_algorithms
  PUBLIC affordflow::types
  PRIVATE pcl_common pcl_io ${OpenCV_LIBS} nlohmann_json::nlohmann_json affordflow_warnings)

find_package(nanoflann REQUIRED)
add_library(affordflow_perception_algorithms STATIC
  perception/cloud_ops.cpp
  perception/cloud_filters.cpp
  perception/depth_cloud.cpp
  perception/icp.cpp
  perception/incorporation.cpp
  perception/kdtree.cpp
  perception/recognition.cpp
  perception/segmentation.cpp
  perception/tool_frame.cpp
)
target_include_directories(affordflow_perception_algorithms PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_include_directories(affordflow_perception_algorithms SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(affordflow_perception_algorithms PUBLIC affordflow::types
                      PRIVATE nanoflann::nanoflann ${OpenCV_LIBS} affordflow_warnings)

# Node adapters: thin classes that declare ports and parameters and call the algorithms. The
# core node library (core, io, perception) is always built; the engine's tests use it.
affordflow_node_library(affordflow_core_nodes
  core/counter_source.cpp
  core/pass_through.cpp
  core/port_types.cpp
  io/cloud_file_nodes.cpp
  io/image_nodes.cpp
  io/table_nodes.cpp
  perception/cloud_op_nodes.cpp
  perception/depth_cloud_nodes.cpp
  perception/incorporation_nodes.cpp
)
target_include_directories(affordflow_core_nodes PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(affordflow_core_nodes
  PUBLIC affordflow_io_algorithms affordflow_perception_algorithms)
add_library(affordflow::io_algorithms ALIAS affordflow_io_algorithms)
add_library(affordflow::perception_algorithms ALIAS affordflow_perception_algorithms)

# Further areas: nodes/<area>/CMakeLists.txt defines the area's algorithm library and its node
# library.
foreach(area features learning scene)
  affordflow_area(${area} with_area)
  if(with_area)
    add_subdirectory(${area})
  endif()
endforeach()
