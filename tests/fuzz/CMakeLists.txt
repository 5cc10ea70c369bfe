# libFuzzer targets, built in the fuzz configuration (tools/fuzz.sh: clang, every library
# instrumented with -fsanitize=fuzzer-no-link plus ASan and UBSan). `fuzz_targets` builds them
# all, and only the libraries they need.
add_custom_target(fuzz_targets)
function(affordflow_fuzz_target name)
  cmake_parse_arguments(F "" "FORMAT" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${F_SOURCES})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  if(F_FORMAT)
    target_compile_definitions(${name} PRIVATE AFFORDFLOW_FUZZ_FORMAT="${F_FORMAT}"
                                               AFFORDFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
  add_dependencies(fuzz_targets ${name})
endfunction()

affordflow_fuzz_target(fuzz_graph_loader
  SOURCES fuzz_graph_loader.cpp ${PROJECT_SOURCE_DIR}/tests/unit/engine/test_nodes.cpp
          ${PROJECT_SOURCE_DIR}/nodes/core/counter_source.cpp
          ${PROJECT_SOURCE_DIR}/nodes/core/pass_through.cpp
          ${PROJECT_SOURCE_DIR}/nodes/core/port_types.cpp
  LIBS affordflow::engine)
target_include_directories(fuzz_graph_loader PRIVATE ${PROJECT_SOURCE_DIR}/nodes)

foreach(format pcd ply image csv json)
  affordflow_fuzz_target(fuzz_${format} FORMAT ${format} SOURCES fuzz_io_files.cpp
                         LIBS affordflow::io_algorithms pcl_common)
  target_include_directories(fuzz_${format} SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
endforeach()
if(TARGET affordflow_learning_algorithms)
  # The learning readers and what loading a model needs, without the experiment, evaluation and
  # report code (none of which reads files).
  find_package(OpenCV 4 REQUIRED COMPONENTS core ml)
  set(dir ${PROJECT_SOURCE_DIR}/nodes/learning)
  add_library(fuzz_learning_readers STATIC
    ${dir}/architectures.cpp ${dir}/dataset_io.cpp ${dir}/grnn.cpp ${dir}/kmeans.cpp
    ${dir}/model.cpp ${dir}/npy.cpp ${dir}/random.cpp ${dir}/simd_matmul.cpp ${dir}/som.cpp
    ${dir}/som_kmeans.cpp ${dir}/svm.cpp)
  target_include_directories(fuzz_learning_readers PUBLIC ${PROJECT_SOURCE_DIR}/nodes)
  target_include_directories(fuzz_learning_readers SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(fuzz_learning_readers
    PUBLIC affordflow::types affordflow::io_algorithms Threads::Threads nlohmann_json::nlohmann_json
           ZLIB::ZLIB ${OpenCV_LIBS})
  set_source_files_properties(${dir}/model.cpp TARGET_DIRECTORY fuzz_learning_readers
                              PROPERTIES COMPILE_DEFINITIONS AFFORDFLOW_VERSION="fuzz")
  # -O0: these Eigen-heavy files take half the fuzz build at -O1; the readers are a small part.
  target_compile_options(fuzz_learning_readers PRIVATE -O0)
  foreach(format dataset npy model)
    affordflow_fuzz_target(fuzz_${format} FORMAT ${format} SOURCES fuzz_learning_files.cpp
                           LIBS fuzz_learning_readers)
  endforeach()
endif()
if(TARGET affordflow_mcap)
  affordflow_fuzz_target(fuzz_mcap SOURCES fuzz_mcap.cpp LIBS affordflow::mcap)
endif()
if(TARGET affordflow_dds_codecs)
  affordflow_fuzz_target(fuzz_cdr SOURCES fuzz_cdr.cpp LIBS affordflow_dds_codecs)
endif()
if(TARGET affordflow_sim_tools)
  affordflow_fuzz_target(fuzz_mesh SOURCES fuzz_mesh.cpp LIBS affordflow_sim_tools)
endif()
