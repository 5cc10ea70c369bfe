# DDS streaming tests. Multi-process tests run inside a private network namespace
# (`unshare -n` + `ip link set lo up`) when the tests run as root: nothing can leave loopback.

# The plain ROS 2 subscriber: its own copy of ROS 2's message definitions, generated in ROS 2's
# package layout (pkg/msg/Name.idl -> pkg/msg/Name.h), nothing from affordflow.
set(ros2_idl_dir ${CMAKE_CURRENT_SOURCE_DIR}/ros2_idl)
set(ros2_gen_dir ${CMAKE_CURRENT_BINARY_DIR}/ros2_generated)
set(ros2_msgs builtin_interfaces/msg/Time std_msgs/msg/Header sensor_msgs/msg/PointField
              sensor_msgs/msg/PointCloud2)
set(ros2_commands)
set(ros2_sources)
set(ros2_idls)
foreach(msg ${ros2_msgs})
  get_filename_component(pkg_dir ${msg} DIRECTORY)
  list(APPEND ros2_idls ${ros2_idl_dir}/${msg}.idl)
  list(APPEND ros2_sources ${ros2_gen_dir}/${msg}.cxx ${ros2_gen_dir}/${msg}PubSubTypes.cxx)
  list(APPEND ros2_commands
       COMMAND ${CMAKE_COMMAND} -E make_directory ${ros2_gen_dir}/${pkg_dir}
       COMMAND ${FASTDDSGEN} -cs -replace -typeros2 -I ${ros2_idl_dir} -d ${ros2_gen_dir}/${pkg_dir}
               ${ros2_idl_dir}/${msg}.idl)
endforeach()
# One command, run in order: fastddsgen rewrites included types into each output directory.
add_custom_command(OUTPUT ${ros2_sources} ${ros2_commands} DEPENDS ${ros2_idls}
                   COMMENT "fastddsgen ROS 2 PointCloud2 (test copy)" VERBATIM)
add_executable(ros2_pointcloud2_subscriber ros2_pointcloud2_subscriber.cpp ${ros2_sources})
set_source_files_properties(${ros2_sources} PROPERTIES COMPILE_OPTIONS "-w")
target_include_directories(ros2_pointcloud2_subscriber SYSTEM PRIVATE ${ros2_gen_dir})
target_link_libraries(ros2_pointcloud2_subscriber PRIVATE fastrtps fastcdr affordflow_warnings)

# The same for visualization_msgs/MarkerArray, in its own directory, every type it needs
# generated in ROS 2's package layout, dependencies first.
set(ros2_marker_dir ${CMAKE_CURRENT_BINARY_DIR}/ros2_generated_markers)
set(ros2_marker_msgs builtin_interfaces/msg/Time builtin_interfaces/msg/Duration
                     std_msgs/msg/Header std_msgs/msg/ColorRGBA geometry_msgs/msg/Point
                     geometry_msgs/msg/Quaternion geometry_msgs/msg/Vector3 geometry_msgs/msg/Pose
                     sensor_msgs/msg/CompressedImage visualization_msgs/msg/UVCoordinate
                     visualization_msgs/msg/MeshFile visualization_msgs/msg/Marker
                     visualization_msgs/msg/MarkerArray)
set(ros2_marker_commands)
set(ros2_marker_sources)
set(ros2_marker_idls)
foreach(msg ${ros2_marker_msgs})
  get_filename_component(pkg_dir ${msg} DIRECTORY)
  list(APPEND ros2_marker_idls ${ros2_idl_dir}/${msg}.idl)
  list(APPEND ros2_marker_sources ${ros2_marker_dir}/${msg}.cxx
                                  ${ros2_marker_dir}/${msg}PubSubTypes.cxx)
  list(APPEND ros2_marker_commands
       COMMAND ${CMAKE_COMMAND} -E make_directory ${ros2_marker_dir}/${pkg_dir}
       COMMAND ${FASTDDSGEN} -cs -replace -typeros2 -I ${ros2_idl_dir} -d ${ros2_marker_dir}/${pkg_dir}
               ${ros2_idl_dir}/${msg}.idl)
endforeach()
add_custom_command(OUTPUT ${ros2_marker_sources} ${ros2_marker_commands}
                   DEPENDS ${ros2_marker_idls}
                   COMMENT "fastddsgen ROS 2 MarkerArray (test copy)" VERBATIM)
add_executable(ros2_marker_subscriber ros2_marker_subscriber.cpp ${ros2_marker_sources})
set_source_files_properties(${ros2_marker_sources} PROPERTIES COMPILE_OPTIONS "-w")
target_include_directories(ros2_marker_subscriber SYSTEM PRIVATE ${ros2_marker_dir}
                                                                   ${ros2_marker_dir}/visualization_msgs/msg)
target_link_libraries(ros2_marker_subscriber PRIVATE fastrtps fastcdr affordflow_warnings)

add_executable(dds_tests test_codecs.cpp test_pubsub.cpp test_processes.cpp)
if(TARGET affordflow_sim_service)
  target_sources(dds_tests PRIVATE test_sim_service.cpp)
  target_link_libraries(dds_tests PRIVATE affordflow::sim_service)
endif()
target_link_libraries(dds_tests PRIVATE affordflow::dds affordflow::all_nodes GTest::gtest_main
                                        affordflow_warnings)
add_dependencies(dds_tests ros2_pointcloud2_subscriber ros2_marker_subscriber)
if(TARGET affordflow_learning_algorithms)
  # The simulator service's action-selection executor (sim_dds) against the in-process one.
  target_link_libraries(dds_tests PRIVATE affordflow::learning_algorithms)
  target_compile_definitions(dds_tests PRIVATE AFFORDFLOW_HAVE_LEARNING)
endif()
# The multi-process tests drive the affordflow CLI.
add_dependencies(dds_tests affordflow)
target_compile_definitions(dds_tests PRIVATE
  AFFORDFLOW_CLI="$<TARGET_FILE:affordflow>"
  ROS2_SUBSCRIBER="$<TARGET_FILE:ros2_pointcloud2_subscriber>"
  LOCAL_PROFILE_XML="${PROJECT_SOURCE_DIR}/dds/profiles/local_only.xml")
gtest_discover_tests(dds_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES TIMEOUT 120 DISCOVERY_TIMEOUT 60)
