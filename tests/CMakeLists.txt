include(GoogleTest)

add_library(affordflow_test_nodes STATIC unit/engine/test_nodes.cpp)
target_link_libraries(affordflow_test_nodes PUBLIC affordflow::engine PRIVATE affordflow_warnings)

add_executable(engine_tests
  unit/engine/test_loader.cpp
  unit/engine/test_node_api.cpp
  unit/engine/test_scheduler.cpp
  unit/engine/test_write_paths.cpp
)
target_link_libraries(engine_tests PRIVATE
  "$<LINK_LIBRARY:WHOLE_ARCHIVE,affordflow_test_nodes>" affordflow::all_nodes
  GTest::gtest_main affordflow_warnings)
# Label `threads`: the suites the ThreadSanitizer preset runs (the scheduler here; process edges,
# DDS and the simulator service in dds_tests).
gtest_discover_tests(engine_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES TIMEOUT 120 LABELS threads DISCOVERY_TIMEOUT 60)

add_executable(node_tests
  unit/nodes/test_cloud_io.cpp
  unit/nodes/test_cloud_ops.cpp
  unit/nodes/test_depth_cloud.cpp
  unit/nodes/test_hostile_files.cpp
  unit/nodes/test_table_io.cpp
)
find_package(OpenCV 4 REQUIRED COMPONENTS core calib3d)  # the depth cloud test's reference
target_include_directories(node_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(node_tests PRIVATE affordflow::io_algorithms affordflow::perception_algorithms
                                         ${OpenCV_LIBS} GTest::gtest_main affordflow_warnings)
gtest_discover_tests(node_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES TIMEOUT 120 DISCOVERY_TIMEOUT 60)

# The CLI end to end: exit codes, golden diagnostics, runs of the shipped example graphs (which
# use every area).
if(NOT AFFORDFLOW_SKIP_AREAS)
  add_test(NAME cli_end_to_end
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/cli_test.sh $<TARGET_FILE:affordflow>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli_end_to_end PROPERTIES TIMEOUT 300)
endif()

# The layering of the source areas (engine/ below nodes/, the simulator above engine/, nodes/,
# dds/ and mcap/): fails naming the include that breaks it.
add_test(NAME layering
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/layering_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(layering PROPERTIES TIMEOUT 60)

# docs/nodes.md is `affordflow nodes --markdown`; this fails, with the command that regenerates
# it, when a node's declaration changed without the reference. Only a build of every area has
# the whole registry, so builds that skip areas do not run it.
if(NOT AFFORDFLOW_SKIP_AREAS)
  add_test(NAME docs_nodes_up_to_date
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/docs_nodes_test.sh
                   $<TARGET_FILE:affordflow>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(docs_nodes_up_to_date PROPERTIES TIMEOUT 60)
endif()

# The `secure` DDS profile between three hosts simulated in network namespaces
# (integration/lib/netns_hosts.sh; needs root; 77 = skipped): authentication, permissions and
# encryption on the wire.
if(TARGET affordflow_sim_service AND TARGET affordflow_sim_nodes)
  add_test(NAME dds_security
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/dds_security_test.sh
                   $<TARGET_FILE:affordflow>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(dds_security PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
  # The simulator service across three such hosts: network and discovery-server profiles, packet
  # loss, a killed host and a host cut off during the gather (needs root and nft; 77 = skipped).
  add_test(NAME many_hosts
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/many_hosts_test.sh
                   $<TARGET_FILE:affordflow>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(many_hosts PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
endif()

# Per-area test suites: tests/unit/<area>/CMakeLists.txt (the perception tests render views with
# the simulator).
foreach(area features learning sim dds mcap)
  affordflow_area(${area} with_area)
  if(with_area)
    add_subdirectory(unit/${area})
  endif()
endforeach()
if(TARGET affordflow_sim)
  add_subdirectory(unit/perception)
endif()
if(TARGET affordflow_sim AND TARGET affordflow_scene_algorithms)
  add_subdirectory(unit/scene)  # its test scenes are rendered by the simulator's camera
endif()

# The thesis's main experiment end to end (the README's first command, about 3 minutes), then
# what its model drives and the other architectures, as separate tests: CTest runs them beside
# the rest instead of one after the other. perceive and table_cleaning use the main run's model
# (a fixture); COST makes CTest start the long ones first.
if(TARGET affordflow_learning_nodes AND TARGET affordflow_feature_nodes AND TARGET affordflow_sim_nodes)
  set(main_experiment_work ${CMAKE_BINARY_DIR}/test_work/main_experiment)
  foreach(part main architectures models perceive table_cleaning)
    add_test(NAME main_experiment_${part}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/main_experiment_test.sh
                     $<TARGET_FILE:affordflow> ${main_experiment_work} ${part}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(main_experiment_${part} PROPERTIES TIMEOUT 1800 LABELS experiment)
    if(AFFORDFLOW_SANITIZE OR AFFORDFLOW_TSAN)
      # Sanitized code runs several times slower: small sizes, the figures' limits are the
      # release run's (main_experiment_test.sh).
      set_tests_properties(main_experiment_${part} PROPERTIES ENVIRONMENT AFFORDFLOW_TEST_SMALL=1)
    endif()
  endforeach()
  set_tests_properties(main_experiment_main PROPERTIES FIXTURES_SETUP main_experiment_model
                                                       COST 1000)
  set_tests_properties(main_experiment_models PROPERTIES COST 900)
  set_tests_properties(main_experiment_architectures PROPERTIES COST 800)
  set_tests_properties(main_experiment_perceive main_experiment_table_cleaning PROPERTIES
                       FIXTURES_REQUIRED main_experiment_model COST 700)
endif()
