# The world interface (world.h), header-only: what a simulator backend
# implements and the runners drive.
add_library(gtrs_world INTERFACE)
target_link_libraries(gtrs_world INTERFACE gtrs_core)

add_library(gtrs_sim
  closed_loop.cc
  evaluation.cc
  expert_drive.cc
  scene_assembly.cc
)
add_library(gtrs::sim ALIAS gtrs_sim)
target_link_libraries(gtrs_sim PUBLIC gtrs_world gtrs_scenario_model gtrs_planner gtrs_metrics gtrs_core)
