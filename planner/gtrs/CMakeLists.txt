# The GTRS planner library. libtorch (Debian's libtorch-dev) is private:
# only the .cc files here and scorer_net.h include it.
find_package(Torch REQUIRED)
add_library(gtrs_planner_gtrs
  dataset.cc
  gtrs_dense_planner.cc
  kmeans.cc
  random_vocab_planner.cc
  scorer.cc
  selection.cc
  train_run.cc
  training.cc
  vocabulary.cc
)
add_library(gtrs::planner_gtrs ALIAS gtrs_planner_gtrs)
target_link_libraries(gtrs_planner_gtrs
  PUBLIC gtrs_planner gtrs_core
  PRIVATE nlohmann_json::nlohmann_json Threads::Threads ${TORCH_LIBRARIES})
target_include_directories(gtrs_planner_gtrs SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
