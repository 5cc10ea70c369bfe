# Affordance learning: plain algorithms over Eigen (+ OpenCV ml for the SVMs), no engine headers.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs ml)
find_package(ZLIB REQUIRED)  # CRC-32 of model files

add_library(affordflow_learning_algorithms STATIC
  architectures.cpp
  dataset_io.cpp
  evaluation.cpp
  experiment.cpp
  grnn.cpp
  kmeans.cpp
  model.cpp
  npy.cpp
  random.cpp
  report.cpp
  simd_matmul.cpp
  som.cpp
  som_kmeans.cpp
  svm.cpp
)
target_include_directories(affordflow_learning_algorithms PUBLIC
                           $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/..>)
target_include_directories(affordflow_learning_algorithms SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(affordflow_learning_algorithms
  PUBLIC affordflow::types affordflow::io_algorithms Threads::Threads
  PRIVATE ${OpenCV_LIBS} nlohmann_json::nlohmann_json ZLIB::ZLIB affordflow_warnings)
set_source_files_properties(model.cpp PROPERTIES COMPILE_DEFINITIONS AFFORDFLOW_VERSION="${PROJECT_VERSION}")

add_library(affordflow::learning_algorithms ALIAS affordflow_learning_algorithms)

affordflow_node_library(affordflow_learning_nodes learn_config.cpp learning_nodes.cpp map_nodes.cpp predict_node.cpp)
target_link_libraries(affordflow_learning_nodes PUBLIC affordflow::learning_algorithms)
