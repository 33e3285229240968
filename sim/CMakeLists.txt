add_library(gtrs_sim
  closed_loop.cc
  evaluation.cc
  expert_drive.cc
  scene_assembly.cc
)
add_library(gtrs::sim ALIAS gtrs_sim)
target_link_libraries(gtrs_sim PUBLIC gtrs_planner gtrs_metrics gtrs_core)
