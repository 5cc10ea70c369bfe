add_executable(bench_scheduler bench_scheduler.cpp)
target_link_libraries(bench_scheduler PRIVATE affordflow::engine affordflow::all_nodes
                                              benchmark::benchmark affordflow_warnings)

add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE affordflow::sim benchmark::benchmark affordflow_warnings)
