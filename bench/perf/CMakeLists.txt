find_package(benchmark REQUIRED)

add_executable(epdms_benchmark epdms_benchmark.cc)
target_link_libraries(epdms_benchmark PRIVATE gtrs_metrics gtrs_core benchmark::benchmark)
target_compile_definitions(epdms_benchmark PRIVATE GTRS_SOURCE_DIR="${GTRS_ROOT}")
