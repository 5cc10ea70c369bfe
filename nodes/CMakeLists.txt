# Algorithm libraries: plain C++ over Eigen/PCL/OpenCV, no engine headers.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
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
  perception/icp.cpp
  perception/incorporation.cpp
  perception/kdtree.cpp
  perception/segmentation.cpp
  perception/tool_frame.cpp
)
target_include_directories(affordflow_perception_algorithms PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_include_directories(affordflow_perception_algorithms SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(affordflow_perception_algorithms PUBLIC affordflow::types
                      PRIVATE nanoflann::nanoflann ${OpenCV_LIBS} affordflow_warnings)

# Node adapters: thin classes that declare ports and parameters and call the algorithms.
add_library(affordflow_nodes STATIC
  core/counter_source.cpp
  core/pass_through.cpp
  core/port_types.cpp
  io/cloud_file_nodes.cpp
  io/image_nodes.cpp
  io/table_nodes.cpp
  perception/cloud_op_nodes.cpp
  perception/incorporation_nodes.cpp
)
target_include_directories(affordflow_nodes PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(affordflow_nodes
  PUBLIC affordflow::engine affordflow_io_algorithms affordflow_perception_algorithms
  PRIVATE affordflow_warnings)

# Nodes register themselves from static initialisers that nothing references by name: link the
# library whole so the linker keeps every registration.
add_library(affordflow_all_nodes INTERFACE)
add_library(affordflow::all_nodes ALIAS affordflow_all_nodes)
target_link_libraries(affordflow_all_nodes INTERFACE "$<LINK_LIBRARY:WHOLE_ARCHIVE,affordflow_nodes>")

# Further areas: each nodes/<area>/CMakeLists.txt defines its algorithm library and adds its node
# adapters to affordflow_nodes with target_sources().
foreach(area features learning)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt AND NOT area IN_LIST AFFORDFLOW_SKIP_AREAS)
    add_subdirectory(${area})
  endif()
endforeach()
