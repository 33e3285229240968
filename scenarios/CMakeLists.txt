# The scenario model (scenario.h) and SUMO lane permissions
# (vehicle_classes.h), header-only: what the simulator
# side needs of a scenario without the suite reader's JSON and XML.
add_library(gtrs_scenario_model INTERFACE)
target_include_directories(gtrs_scenario_model INTERFACE ${GTRS_ROOT})

add_library(gtrs_scenarios
  suite_io.cc
)
add_library(gtrs::scenarios ALIAS gtrs_scenarios)
target_include_directories(gtrs_scenarios PUBLIC ${GTRS_ROOT})
target_link_libraries(gtrs_scenarios
  PUBLIC gtrs_scenario_model gtrs_core
  PRIVATE nlohmann_json::nlohmann_json tinyxml2::tinyxml2)
