add_library(gtrs_planner
  constant_velocity.cc
  driving_command.cc
  pdm_closed.cc
)
add_library(gtrs::planner ALIAS gtrs_planner)
target_link_libraries(gtrs_planner PUBLIC gtrs_metrics gtrs_core)
