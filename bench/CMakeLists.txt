find_package(CLI11 REQUIRED)

add_library(gtrs_bench
  score_command.cc
)
add_library(gtrs::bench ALIAS gtrs_bench)
target_link_libraries(gtrs_bench PUBLIC gtrs_metrics gtrs_core PRIVATE nlohmann_json::nlohmann_json)

add_executable(gtrs-bench main.cc)
target_link_libraries(gtrs-bench PRIVATE gtrs_bench CLI11::CLI11)

if(GTRS_BUILD_PERF)
  add_subdirectory(perf)
endif()
