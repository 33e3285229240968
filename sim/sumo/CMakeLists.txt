# The SUMO backend of sim::World. libsumo stays PRIVATE: nothing above this
# target sees a SUMO header.
find_package(SUMO CONFIG QUIET HINTS /usr/share/sumo/cmake)
# Global, so that the harness-fault tests (tests/bench/sumo_run_test.cc) can
# break a running simulation through libsumo itself.
if(TARGET SUMO::libsumocpp)
  set_target_properties(SUMO::libsumocpp PROPERTIES IMPORTED_GLOBAL TRUE)
  set(GTRS_SUMO_TARGET SUMO::libsumocpp CACHE INTERNAL "libsumo's target")
else()
  # Fallback when SUMOConfig.cmake is missing or unusable.
  find_library(GTRS_SUMOCPP_LIBRARY sumocpp REQUIRED)
  find_path(GTRS_SUMO_INCLUDE_DIR libsumo/libsumo.h REQUIRED)
  add_library(gtrs_sumocpp SHARED IMPORTED GLOBAL)
  set_target_properties(gtrs_sumocpp PROPERTIES
    IMPORTED_LOCATION ${GTRS_SUMOCPP_LIBRARY}
    INTERFACE_INCLUDE_DIRECTORIES ${GTRS_SUMO_INCLUDE_DIR})
  set(GTRS_SUMO_TARGET gtrs_sumocpp CACHE INTERNAL "libsumo's target")
endif()

add_library(gtrs_sim_sumo
  map_geometry.cc
  network.cc
  state_cache.cc
  state_file.cc
  sumo_world.cc
  sumo_world_ego.cc
  sumo_world_observe.cc
  sumo_world_state.cc
)
add_library(gtrs::sim_sumo ALIAS gtrs_sim_sumo)
target_link_libraries(gtrs_sim_sumo PUBLIC gtrs_world gtrs_scenario_model gtrs_core PRIVATE ${GTRS_SUMO_TARGET})

# The backend's revision for cached handover states (state_cache.h): a digest
# of its own sources, so that a change to how worlds are built makes every
# cached state stale. Editing a source re-runs this configuration.
file(GLOB gtrs_sumo_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
list(SORT gtrs_sumo_sources)
set(gtrs_sumo_digest_input "")
foreach(f ${gtrs_sumo_sources})
  file(SHA256 ${f} f_digest)
  get_filename_component(f_name ${f} NAME)
  string(APPEND gtrs_sumo_digest_input "${f_name} ${f_digest}\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${f})
endforeach()
string(SHA256 GTRS_SUMO_BACKEND_REVISION "${gtrs_sumo_digest_input}")
set_source_files_properties(state_cache.cc PROPERTIES
  COMPILE_DEFINITIONS GTRS_SUMO_BACKEND_REVISION="${GTRS_SUMO_BACKEND_REVISION}")
