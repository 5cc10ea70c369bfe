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

# Provenance and the graph nodes (mcap_record, mcap_source): messages go through the DDS area's
# codecs (dds/codecs.h), the one message layer of DDS and MCAP.
if(TARGET affordflow_dds)
  add_library(affordflow_mcap_provenance STATIC nodes/provenance.cpp)
  add_library(affordflow::mcap_provenance ALIAS affordflow_mcap_provenance)
  target_include_directories(affordflow_mcap_provenance PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/nodes>)
  target_link_libraries(affordflow_mcap_provenance
    PUBLIC affordflow::mcap affordflow::engine
    PRIVATE yaml-cpp affordflow_warnings)
  target_compile_definitions(affordflow_mcap_provenance PRIVATE AFFORDFLOW_VERSION="${PROJECT_VERSION}")
  affordflow_node_library(affordflow_mcap_nodes nodes/mcap_nodes.cpp)
  target_link_libraries(affordflow_mcap_nodes PUBLIC affordflow::mcap_provenance affordflow::dds
                        PRIVATE spdlog::spdlog)
endif()
