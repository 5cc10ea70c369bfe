add_executable(bench_scheduler bench_scheduler.cpp)
target_link_libraries(bench_scheduler PRIVATE affordflow::engine affordflow::all_nodes
                                              benchmark::benchmark affordflow_warnings)


if(TARGET affordflow_sim)
  add_executable(bench_sim bench_sim.cpp)
  target_link_libraries(bench_sim PRIVATE affordflow::sim benchmark::benchmark affordflow_warnings)
endif()

if(TARGET affordflow_learning_algorithms)
  add_executable(bench_som bench_som.cpp)
  target_link_libraries(bench_som PRIVATE affordflow::learning_algorithms benchmark::benchmark
                                          affordflow_warnings)
  add_executable(bench_model bench_model.cpp)
  target_link_libraries(bench_model PRIVATE affordflow::learning_algorithms benchmark::benchmark
                                            affordflow_warnings)
endif()

# Functional features, with PCL's NormalEstimation for comparison (PCL only in this executable).
if(TARGET affordflow_features_algorithms)
  find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree search features)
  find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)
  add_executable(bench_features bench_features.cpp)
  target_include_directories(bench_features SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(bench_features PRIVATE affordflow::features_algorithms
                                               affordflow::io_algorithms pcl_common pcl_kdtree
                                               pcl_search pcl_features ${OpenCV_LIBS}
                                               benchmark::benchmark affordflow_warnings)
endif()

# Depth image + CameraInfo -> cloud, from their CDR messages.
if(TARGET affordflow_dds_codecs)
  add_executable(bench_depth bench_depth.cpp)
  target_link_libraries(bench_depth PRIVATE affordflow::perception_algorithms affordflow_dds_codecs
                                            benchmark::benchmark affordflow_warnings)
endif()

# The Python module's overhead beside the C++ it calls (an embedded interpreter imports the build
# tree's package).
if(TARGET _affordflow AND TARGET affordflow_features_algorithms)
  add_executable(bench_python bench_python.cpp)
  target_link_libraries(bench_python PRIVATE pybind11::embed affordflow::features_algorithms
                                             benchmark::benchmark affordflow_warnings)
  target_compile_definitions(bench_python PRIVATE
                             AFFORDFLOW_PYTHON_DIR="${CMAKE_BINARY_DIR}/python")
  add_dependencies(bench_python affordflow_python)
endif()

# Tool incorporation, with PCL's IterativeClosestPoint for comparison (PCL only in this file).
if(TARGET affordflow_sim)
  find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree search registration)
  add_executable(bench_perception bench_perception.cpp)
  target_include_directories(bench_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(bench_perception PRIVATE affordflow::perception_algorithms affordflow::sim
                                                 pcl_common pcl_kdtree pcl_search pcl_registration
                                                 benchmark::benchmark affordflow_warnings)
  # GCC 12 reports -Warray-bounds false positives inside Eigen as instantiated by PCL's ICP.
  set_source_files_properties(bench_perception.cpp PROPERTIES COMPILE_OPTIONS "-Wno-array-bounds")
endif()

# MCAP recording and replay throughput.
if(TARGET affordflow_mcap_provenance AND TARGET affordflow_sim)  # the clouds come from the simulator
  add_executable(bench_mcap bench_mcap.cpp)
  target_link_libraries(bench_mcap PRIVATE affordflow::mcap_provenance affordflow::dds affordflow::all_nodes affordflow::sim
                                           benchmark::benchmark affordflow_warnings)
endif()

# DDS: two-process latency and throughput (a plain executable, not Google Benchmark: it spawns
# its own subscriber process).
if(TARGET affordflow_dds)
  add_executable(bench_dds bench_dds.cpp)
  target_link_libraries(bench_dds PRIVATE affordflow::dds affordflow::all_nodes affordflow_warnings)
endif()

# The OctoMap scene map (the frames it fuses are rendered by the simulator's camera).
if(TARGET affordflow_sim AND TARGET affordflow_scene_algorithms)
  add_executable(bench_scene bench_scene.cpp)
  target_link_libraries(bench_scene PRIVATE affordflow::scene_algorithms affordflow::sim
                                            benchmark::benchmark affordflow_warnings)
endif()
