find_package(CLI11 REQUIRED)
find_package(SQLite3 REQUIRED)

# The commands that need neither the simulator, the renderer nor libtorch
# (score and the commands on recorded runs): the light gtrs-bench links only
# these, so that it starts in milliseconds.
add_library(gtrs_bench_results
  compare_command.cc
  results/compare.cc
  results/paired_stats.cc
  results/report_html.cc
  results/run_folder.cc
  results/run_scores.cc
  results/store.cc
  score_command.cc
  tables.cc
  workers.cc
)
target_link_libraries(gtrs_bench_results PUBLIC gtrs_metrics gtrs_core nlohmann_json::nlohmann_json PRIVATE CLI11::CLI11 SQLite::SQLite3)

add_library(gtrs_bench
  cache_command.cc
  collect_command.cc
  compare_pictures.cc
  corruptions.cc
  export_command.cc
  render_command.cc
  replay.cc
  revision.cc
  planners.cc
  run_command.cc
  worker_json.cc
  sweep_command.cc
  train_command.cc
  video_command.cc
  vocab_command.cc
)
add_library(gtrs::bench ALIAS gtrs_bench)
target_link_libraries(gtrs_bench PUBLIC gtrs_bench_results gtrs_sim gtrs_scenarios gtrs_render gtrs_planner_gtrs gtrs_planner_external gtrs_planner gtrs_metrics gtrs_core nlohmann_json::nlohmann_json PRIVATE CLI11::CLI11 SQLite::SQLite3)
execute_process(COMMAND git -C ${GTRS_ROOT} rev-parse HEAD OUTPUT_VARIABLE GTRS_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT GTRS_GIT_REVISION)
  set(GTRS_GIT_REVISION unknown)
endif()
# Re-run this configuration when HEAD moves (a commit or a checkout), so that
# manifests never record a stale revision.
execute_process(COMMAND git -C ${GTRS_ROOT} symbolic-ref -q HEAD OUTPUT_VARIABLE gtrs_head_ref
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
foreach(ref HEAD ${gtrs_head_ref})
  execute_process(COMMAND git -C ${GTRS_ROOT} rev-parse --git-path ${ref} OUTPUT_VARIABLE ref_file
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(ref_file)
    get_filename_component(ref_file "${ref_file}" ABSOLUTE BASE_DIR ${GTRS_ROOT})
    if(EXISTS "${ref_file}")
      set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${ref_file}")
    endif()
  endif()
endforeach()
set_source_files_properties(revision.cc PROPERTIES COMPILE_DEFINITIONS GTRS_GIT_REVISION="${GTRS_GIT_REVISION}")

# run --mpi (OpenMPI): the only target that sees mpi.h.
# The C API from C++ (no deprecated C++ bindings).
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI REQUIRED COMPONENTS CXX)
add_library(gtrs_bench_mpi mpi/mpi_run.cc)
target_link_libraries(gtrs_bench_mpi PUBLIC gtrs_bench PRIVATE MPI::MPI_CXX)

# gtrs-bench runs score, compare (without --html), report, runs and import
# itself and hands every other command to gtrs-bench-full beside it.
add_executable(gtrs-bench main.cc)
target_link_libraries(gtrs-bench PRIVATE gtrs_bench_results CLI11::CLI11)
target_link_options(gtrs-bench PRIVATE -Wl,--as-needed)
add_executable(gtrs-bench-full full_main.cc)
target_link_libraries(gtrs-bench-full PRIVATE gtrs_bench gtrs_bench_mpi gtrs_sim_sumo CLI11::CLI11)
add_dependencies(gtrs-bench gtrs-bench-full)

if(GTRS_BUILD_PERF)
  add_subdirectory(perf)
endif()
