# Built in a fuzz-only configuration (see tools/fuzz.sh): clang, libFuzzer, ASan + UBSan.
add_executable(fuzz_graph_loader
  fuzz_graph_loader.cpp
  ${PROJECT_SOURCE_DIR}/tests/unit/engine/test_nodes.cpp
  ${PROJECT_SOURCE_DIR}/nodes/core/counter_source.cpp
  ${PROJECT_SOURCE_DIR}/nodes/core/pass_through.cpp
  ${PROJECT_SOURCE_DIR}/nodes/core/port_types.cpp
)
target_compile_options(fuzz_graph_loader PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(fuzz_graph_loader PRIVATE -fsanitize=fuzzer,address,undefined)
target_include_directories(fuzz_graph_loader PRIVATE ${PROJECT_SOURCE_DIR}/nodes)
target_link_libraries(fuzz_graph_loader PRIVATE affordflow::engine)
