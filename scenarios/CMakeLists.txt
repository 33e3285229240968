add_library(gtrs_scenarios
  suite_io.cc
)
add_library(gtrs::scenarios ALIAS gtrs_scenarios)
target_include_directories(gtrs_scenarios PUBLIC ${GTRS_ROOT})
target_link_libraries(gtrs_scenarios
  PUBLIC gtrs_core
  PRIVATE nlohmann_json::nlohmann_json tinyxml2::tinyxml2)
