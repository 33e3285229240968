find_package(CLI11 REQUIRED)

add_library(gtrs_bench
  collect_command.cc
  export_command.cc
  render_command.cc
  run_command.cc
  workers.cc
  score_command.cc
  tables.cc
  vocab_command.cc
)
add_library(gtrs::bench ALIAS gtrs_bench)
target_link_libraries(gtrs_bench PUBLIC gtrs_sim gtrs_render gtrs_planner_gtrs gtrs_planner gtrs_metrics gtrs_core PRIVATE nlohmann_json::nlohmann_json)
execute_process(COMMAND git -C ${GTRS_ROOT} rev-parse HEAD OUTPUT_VARIABLE GTRS_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT GTRS_GIT_REVISION)
  set(GTRS_GIT_REVISION unknown)
endif()
target_compile_definitions(gtrs_bench PRIVATE GTRS_GIT_REVISION="${GTRS_GIT_REVISION}")

add_executable(gtrs-bench main.cc)
target_link_libraries(gtrs-bench PRIVATE gtrs_bench gtrs_scenarios gtrs_sim_sumo CLI11::CLI11)

if(GTRS_BUILD_PERF)
  add_subdirectory(perf)
endif()
