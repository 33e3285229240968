add_library(gtrs_metrics
  closed_loop_score.cc
  comfort.cc
  epdms.cc
  metric_version.cc
  path.cc
  route_centerline.cc
  savgol.cc
  scene_context.cc
  sub_metrics.cc
  tracker.cc
  two_stage.cc
)
add_library(gtrs::metrics ALIAS gtrs_metrics)
target_link_libraries(gtrs_metrics PUBLIC gtrs_core Threads::Threads PRIVATE Eigen3::Eigen)
