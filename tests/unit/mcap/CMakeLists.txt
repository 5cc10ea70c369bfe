# MCAP recording and replay.
add_executable(mcap_format_tests test_format.cpp)
target_link_libraries(mcap_format_tests PRIVATE affordflow::mcap GTest::gtest_main affordflow_warnings)
gtest_discover_tests(mcap_format_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES TIMEOUT 300 DISCOVERY_TIMEOUT 60)

# Message codecs (the DDS area's) and the MCAP nodes.
if(TARGET affordflow_mcap_provenance)
  add_executable(mcap_message_tests test_messages.cpp)
  target_link_libraries(mcap_message_tests PRIVATE affordflow::mcap_provenance affordflow::dds
                        affordflow::all_nodes GTest::gtest_main affordflow_warnings)
  gtest_discover_tests(mcap_message_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                       PROPERTIES TIMEOUT 120 DISCOVERY_TIMEOUT 60)
endif()

# Recording and replay through the CLI: determinism, bag info, SIGKILL recovery, full disk (the
# recorded graphs use every area).
if(NOT AFFORDFLOW_SKIP_AREAS)
  add_test(NAME mcap_cli_end_to_end
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/integration/mcap_cli_test.sh $<TARGET_FILE:affordflow>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(mcap_cli_end_to_end PROPERTIES TIMEOUT 300)
endif()

# Recording DDS topics with `affordflow record` (needs the CLI).
if(TARGET affordflow_mcap_provenance)
  add_executable(mcap_dds_tests test_dds_record.cpp)
  target_link_libraries(mcap_dds_tests PRIVATE affordflow::mcap_provenance affordflow::dds affordflow::all_nodes
                        GTest::gtest_main affordflow_warnings)
  add_dependencies(mcap_dds_tests affordflow)
  target_compile_definitions(mcap_dds_tests PRIVATE
    AFFORDFLOW_CLI="$<TARGET_FILE:affordflow>"
    LOCAL_PROFILE_XML="${PROJECT_SOURCE_DIR}/dds/profiles/local_only.xml")
  gtest_discover_tests(mcap_dds_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                       PROPERTIES TIMEOUT 180 DISCOVERY_TIMEOUT 60)
endif()

# The file opens with the MCAP reference reader (@mcap/core through Node.js; npm packages from
# tools/install_deps.sh). Skipped (exit 77) when Node.js is absent.
if(NOT AFFORDFLOW_SKIP_AREAS)
  add_test(NAME mcap_js_crosscheck
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/mcap_js/run_check.sh $<TARGET_FILE:affordflow>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(mcap_js_crosscheck PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
  # Files other tools write, in every layout the reference writer offers, read by affordflow.
  add_test(NAME mcap_foreign_files
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/mcap_js/foreign_files.sh $<TARGET_FILE:affordflow>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(mcap_foreign_files PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
endif()
