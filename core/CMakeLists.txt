add_library(gtrs_core
  area_grid.cc
  base64.cc
  child_process.cc
  geometry.cc
  npy.cc
  png.cc
  rotated_frame.cc
  json_reader.cc
  scene_io.cc
  files.cc
  sha256.cc
)
add_library(gtrs::core ALIAS gtrs_core)
target_include_directories(gtrs_core PUBLIC ${GTRS_ROOT})
find_package(PNG REQUIRED)
target_link_libraries(gtrs_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE OpenSSL::Crypto PNG::PNG)
