# The readers of what training reads and writes (dataset shards and
# manifests, checkpoint manifests) and the generator's arithmetic, without
# libtorch: the light and sanitizer builds parse, fuzz and test them.
add_library(gtrs_planner_data
  checkpoint_manifest.cc
  dataset.cc
  diffusion_math.cc
  vocabulary.cc
)
target_link_libraries(gtrs_planner_data
  PUBLIC gtrs_metrics gtrs_core nlohmann_json::nlohmann_json
  PRIVATE Eigen3::Eigen)
if(GTRS_LIGHT_MODULES)
  return()
endif()

# The GTRS planner library. libtorch (Debian's libtorch-dev) is private:
# only the .cc files here and scorer_net.h include it.
find_package(Torch REQUIRED)
add_library(gtrs_planner_gtrs
  diffusion_policy.cc
  dp_planner.cc
  ensemble_planner.cc
  gtrs_dense_planner.cc
  kmeans.cc
  random_vocab_planner.cc
  scorer.cc
  selection.cc
  train_run.cc
  training.cc
)
add_library(gtrs::planner_gtrs ALIAS gtrs_planner_gtrs)
target_link_libraries(gtrs_planner_gtrs
  PUBLIC gtrs_planner_data gtrs_planner gtrs_core
  PRIVATE nlohmann_json::nlohmann_json Threads::Threads ${TORCH_LIBRARIES})
target_include_directories(gtrs_planner_gtrs SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
