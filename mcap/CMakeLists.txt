# MCAP recording and replay. affordflow_mcap is the file format alone (writer, reader,
# recovery, the ros2 profile's schemas): no engine dependency. The graph nodes (mcap_record,
# mcap_source) join the whole-archive node library and use the DDS area's CDR codecs.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(ZLIB REQUIRED)  # CRC-32

add_library(affordflow_mcap STATIC
  src/compression.cpp
  src/crc32.cpp
  src/reader.cpp
  src/recover.cpp
  src/ros2.cpp
  src/writer.cpp
)
add_library(affordflow::mcap ALIAS affordflow_mcap)
target_include_directories(affordflow_mcap PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(affordflow_mcap PRIVATE PkgConfig::ZSTD PkgConfig::LZ4 ZLIB::ZLIB affordflow_warnings)

# Graph nodes and message codecs: need the DDS area (CDR types and codecs) and the simulator
# (CameraView).
if(TARGET affordflow_dds AND TARGET affordflow::sim)
  add_library(affordflow_mcap_codecs STATIC nodes/port_codecs.cpp nodes/provenance.cpp)
  target_include_directories(affordflow_mcap_codecs PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/nodes>)
  target_link_libraries(affordflow_mcap_codecs
    PUBLIC affordflow::mcap affordflow::engine
    PRIVATE affordflow::dds affordflow::sim yaml-cpp affordflow_warnings)
  target_compile_definitions(affordflow_mcap_codecs PRIVATE AFFORDFLOW_VERSION="${PROJECT_VERSION}")
  target_sources(affordflow_nodes PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/nodes/mcap_nodes.cpp)
  target_include_directories(affordflow_nodes PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/nodes)
  target_link_libraries(affordflow_nodes PUBLIC affordflow_mcap_codecs PRIVATE affordflow::dds spdlog::spdlog)
endif()
