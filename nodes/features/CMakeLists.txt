# Functional features: normals, OMS-EGI, augmentation, 2D shape features, scaling.
find_package(nanoflann REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)

# Algorithms: plain C++ over Eigen, nanoflann and OpenCV; no engine headers. Included as
# "features/<name>.h" (the include root is nodes/).
add_library(affordflow_features_algorithms STATIC
  augment.cpp
  feature_scaler.cpp
  neighbour_search.cpp
  normals.cpp
  omsegi.cpp
  shape2d.cpp
)
target_include_directories(affordflow_features_algorithms PUBLIC
                           $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/..>)
target_include_directories(affordflow_features_algorithms SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(affordflow_features_algorithms
  PUBLIC affordflow::types Eigen3::Eigen
  PRIVATE nanoflann::nanoflann ${OpenCV_LIBS} affordflow_warnings)

add_library(affordflow::features_algorithms ALIAS affordflow_features_algorithms)

affordflow_node_library(affordflow_feature_nodes feature_nodes.cpp omsegi_nodes.cpp shape2d_nodes.cpp)
target_link_libraries(affordflow_feature_nodes PUBLIC affordflow::features_algorithms)
