find_package(benchmark REQUIRED)

add_executable(epdms_benchmark epdms_benchmark.cc)
target_link_libraries(epdms_benchmark PRIVATE gtrs_metrics gtrs_core benchmark::benchmark)
target_compile_definitions(epdms_benchmark PRIVATE GTRS_SOURCE_DIR="${GTRS_ROOT}")

add_executable(render_benchmark render_benchmark.cc)
target_link_libraries(render_benchmark PRIVATE gtrs_render gtrs_core benchmark::benchmark)
target_compile_definitions(render_benchmark PRIVATE GTRS_SOURCE_DIR="${GTRS_ROOT}")

add_executable(render_share render_share.cc)
target_link_libraries(render_share PRIVATE gtrs_bench gtrs_scenarios gtrs_sim_sumo)
target_compile_definitions(render_share PRIVATE GTRS_SOURCE_DIR="${GTRS_ROOT}")

add_executable(generator_benchmark generator_benchmark.cc)
target_link_libraries(generator_benchmark PRIVATE gtrs_planner_gtrs benchmark::benchmark)

add_executable(scorer_benchmark scorer_benchmark.cc)
target_link_libraries(scorer_benchmark PRIVATE gtrs_planner_gtrs benchmark::benchmark)

add_executable(world_benchmark world_benchmark.cc)
target_link_libraries(world_benchmark PRIVATE gtrs_sim gtrs_sim_sumo gtrs_scenarios gtrs_core benchmark::benchmark)
target_compile_definitions(world_benchmark PRIVATE GTRS_SOURCE_DIR="${GTRS_ROOT}")
# Not a timing benchmark: how much a scorer checkpoint's logits depend on its view.
add_executable(view_sensitivity view_sensitivity.cc)
target_link_libraries(view_sensitivity PRIVATE gtrs_planner_gtrs)
