# MCAP recording and replay. affordflow_mcap is the file format alone (writer, reader,
# recovery, the ros2 profile's schemas): no engine dependency.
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

# Message codecs, provenance and the graph nodes (mcap_record, mcap_source): they use the DDS
# area's CDR types and codecs.
if(TARGET affordflow_dds)
  add_library(affordflow_mcap_codecs STATIC nodes/port_codecs.cpp nodes/provenance.cpp)
  add_library(affordflow::mcap_codecs ALIAS affordflow_mcap_codecs)
  target_include_directories(affordflow_mcap_codecs PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/nodes>)
  target_link_libraries(affordflow_mcap_codecs
    PUBLIC affordflow::mcap affordflow::engine
    PRIVATE affordflow::dds yaml-cpp affordflow_warnings)
  target_compile_definitions(affordflow_mcap_codecs PRIVATE AFFORDFLOW_VERSION="${PROJECT_VERSION}")
  affordflow_node_library(affordflow_mcap_nodes nodes/mcap_nodes.cpp)
  target_link_libraries(affordflow_mcap_nodes PUBLIC affordflow::mcap_codecs
                        PRIVATE affordflow::dds spdlog::spdlog)
endif()
