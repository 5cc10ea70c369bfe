# DDS streaming: message schemas (schemas/*.idl, C++ generated at build time by
# fastddsgen), codecs between engine port types and messages, participants with a local-only
# default profile, and the dds_publish / dds_subscribe node types.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

# One custom command generates every IDL file: fastddsgen also writes the types of the files an
# IDL includes into the output directory, so separate commands would race on those files.
# -cs: IDL is case-insensitive by default, which rejects ROS 2's own definitions (a member
# `transform` of type Transform); -typeros2: ROS 2 DDS type names (sensor_msgs::msg::dds_::PointCloud2_).
set(AFFORDFLOW_SCHEMA_DIR ${PROJECT_SOURCE_DIR}/schemas)
set(AFFORDFLOW_DDS_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(schema_stems builtin_interfaces std_msgs sensor_msgs geometry_msgs visualization_msgs
                 affordflow_msgs)
set(schema_files)
set(generated_sources)
set(generated_outputs)
foreach(stem ${schema_stems})
  list(APPEND schema_files ${AFFORDFLOW_SCHEMA_DIR}/${stem}.idl)
  list(APPEND generated_sources ${AFFORDFLOW_DDS_GENERATED}/${stem}.cxx
                                ${AFFORDFLOW_DDS_GENERATED}/${stem}PubSubTypes.cxx)
  list(APPEND generated_outputs ${AFFORDFLOW_DDS_GENERATED}/${stem}.h
                                ${AFFORDFLOW_DDS_GENERATED}/${stem}PubSubTypes.h)
endforeach()
add_custom_command(
  OUTPUT ${generated_sources} ${generated_outputs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${AFFORDFLOW_DDS_GENERATED}
  COMMAND ${FASTDDSGEN} -cs -replace -typeros2 -I ${AFFORDFLOW_SCHEMA_DIR} -d ${AFFORDFLOW_DDS_GENERATED}
          ${schema_files}
  DEPENDS ${schema_files}
  COMMENT "fastddsgen schemas/*.idl"
  VERBATIM)

add_library(affordflow_dds_types STATIC ${generated_sources})
# Generated code is not ours: no warnings from it, and its headers are SYSTEM for our code.
set_source_files_properties(${generated_sources} PROPERTIES COMPILE_OPTIONS "-w")
target_include_directories(affordflow_dds_types SYSTEM PUBLIC $<BUILD_INTERFACE:${AFFORDFLOW_DDS_GENERATED}>)
target_link_libraries(affordflow_dds_types PUBLIC fastrtps fastcdr)
set_target_properties(affordflow_dds_types PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The message layer alone (port values <-> ROS 2 messages in CDR): no participants, so the CDR
# fuzz target builds without the rest.
add_library(affordflow_dds_codecs STATIC
  src/codecs.cpp
  src/conversions.cpp
)
target_include_directories(affordflow_dds_codecs PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(affordflow_dds_codecs
  PUBLIC affordflow::engine affordflow_dds_types nlohmann_json::nlohmann_json
  PRIVATE affordflow_warnings)

add_library(affordflow_dds STATIC
  src/edge_qos.cpp
  src/participant.cpp
  src/placement.cpp
  src/shm_cleanup.cpp
  src/topic_names.cpp
)
add_library(affordflow::dds ALIAS affordflow_dds)
target_include_directories(affordflow_dds PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(affordflow_dds
  PUBLIC affordflow::engine affordflow_dds_codecs affordflow_dds_types nlohmann_json::nlohmann_json
  PRIVATE spdlog::spdlog affordflow_warnings)

affordflow_node_library(affordflow_dds_nodes nodes/dds_nodes.cpp nodes/edge_nodes.cpp)
target_link_libraries(affordflow_dds_nodes PUBLIC affordflow::dds PRIVATE spdlog::spdlog)

install(FILES ${AFFORDFLOW_SCHEMA_DIR}/builtin_interfaces.idl ${AFFORDFLOW_SCHEMA_DIR}/std_msgs.idl
              ${AFFORDFLOW_SCHEMA_DIR}/sensor_msgs.idl ${AFFORDFLOW_SCHEMA_DIR}/geometry_msgs.idl
              ${AFFORDFLOW_SCHEMA_DIR}/visualization_msgs.idl
              ${AFFORDFLOW_SCHEMA_DIR}/affordflow_msgs.idl
        DESTINATION share/affordflow/schemas)
install(FILES profiles/local_only.xml profiles/discovery_client.xml DESTINATION share/affordflow/dds)
