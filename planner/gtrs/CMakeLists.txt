# The GTRS planner library. Vocabularies, k-means and datasets need no
# torch; the scorer (libtorch, private) joins later.
add_library(gtrs_planner_gtrs
  dataset.cc
  kmeans.cc
  vocabulary.cc
)
add_library(gtrs::planner_gtrs ALIAS gtrs_planner_gtrs)
target_link_libraries(gtrs_planner_gtrs
  PUBLIC gtrs_planner gtrs_core
  PRIVATE gtrs_render nlohmann_json::nlohmann_json Threads::Threads)
